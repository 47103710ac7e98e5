# One random pulse of point force per episode (docs/model.md §3).
_target_: sweep.envs.pulses.RandomPulses
name: one_pulse
env: viscous
eval: [one_pulse, two_pulses, three_pulses]
n_pulses: 1
forcing: ${forcing}
ranges: ${env.pulse_ranges}
