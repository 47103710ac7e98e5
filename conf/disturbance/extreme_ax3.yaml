name: extreme_ax3
env: viscous
eval: [one_pulse, two_pulses, three_pulses]
