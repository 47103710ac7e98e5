# Follow the paper's text except where its own numbers show the authors' code's values
# were used (docs/model.md §7). Every value that differs between the two lives here.
name: paper
target_policy_noise: 0.1        # TD3 target policy smoothing (paper §4)
smooth_amplitude: "n"           # smooth disturbance: Fourier amplitudes D_n/n (paper text)
wake_input: zoh                 # Wagner: exact zero-order hold of the whole system
wake_c: exact                   # Wagner: Jones' Ĉ₁ = 0.216015 (derived; the paper prints 0.2161)
pressure_factor: paper          # Wagner: circulatory Δp shape √((c/2 − x̂)/(c/2 + x̂))
# viscous pressure sensors: 7 points equally spaced over 30–70 % chord (paper text)
viscous_sensors: [-0.2, -0.133333333333, -0.066666666667, 0.0, 0.066666666667, 0.133333333333, 0.2]
