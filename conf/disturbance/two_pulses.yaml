# Two random pulses of point force per episode (docs/model.md §3).
_target_: sweep.envs.pulses.RandomPulses
name: two_pulses
env: viscous
eval: [one_pulse, two_pulses, three_pulses]
n_pulses: 2
forcing: ${forcing}
ranges: ${env.pulse_ranges}
