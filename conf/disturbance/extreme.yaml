# The Table's extreme episode: three pulses at t₀ = 0.5, 0.8, 1.1, y₀ = ∓0.25, the
# strongest amplitudes, σ = 0.04 (docs/model.md §3).
_target_: sweep.envs.pulses.extreme
name: extreme
env: viscous
eval: [one_pulse, two_pulses, three_pulses]
forcing: ${forcing}
ranges: ${env.pulse_ranges}
