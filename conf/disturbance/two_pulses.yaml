name: two_pulses
env: viscous
eval: [one_pulse, two_pulses, three_pulses]
