# The Table's representative episode: two pulses at y₀ = −0.125, every other parameter at
# the mean of its distribution (docs/model.md §3).
_target_: sweep.envs.pulses.representative
name: representative
env: viscous
eval: [one_pulse, two_pulses, three_pulses]
forcing: ${forcing}
ranges: ${env.pulse_ranges}
