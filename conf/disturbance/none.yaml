# No disturbance (tests, step responses), for either env.
_target_: sweep.envs.pomdp.no_disturbance
name: none
envs: [wagner, viscous]
eval: [none]
