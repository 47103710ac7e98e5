# No control: a = 0.
_target_: sweep.controllers.NoControl
name: none
label: none
envs: [wagner, viscous]
