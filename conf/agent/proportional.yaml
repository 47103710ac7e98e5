# Proportional feedback on the delayed, scaled lift observation: a = −gain·c_L/s_L.
_target_: sweep.controllers.Proportional
name: proportional
label: proportional-${.gain}
envs: [wagner, viscous]
gain: 0.5
