name: extreme
env: viscous
eval: [one_pulse, two_pulses, three_pulses]
