# The extreme episode with A_x = 3, the top of the paper text's horizontal range, instead
# of the forcing's amp_x_max (docs/fidelity.md §2: on Δx/2 and on the larger box it gives
# the paper's no-control numbers; on the paper's grid none of the readings does).
_target_: sweep.envs.pulses.extreme
name: extreme_ax3
env: viscous
eval: [one_pulse, two_pulses, three_pulses]
forcing: ${forcing}
ranges: ${env.pulse_ranges}
amp_x: 3.0
