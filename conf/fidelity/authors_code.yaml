# Every value from the authors' code (docs/model.md §7).
name: authors_code
target_policy_noise: 0.2        # SB3's default, which their scripts keep
smooth_amplitude: "n+1"         # smooth disturbance: D_n/(n + 1)
wake_input: held                # Wagner: wake input 2π α_eff held at its start-of-step value
wake_c: authors_code            # Wagner: the rounded Ĉ = [0.2161, 0.0273] the code uses
pressure_factor: authors_code   # Wagner: the inverse shape (singular at the trailing edge)
# viscous pressure sensors: 7 points equally spaced over 20–80 % chord
viscous_sensors: [-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3]
