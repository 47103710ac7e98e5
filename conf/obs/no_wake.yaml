# α, α̇ and the delayed lift c_L/s_L (docs/model.md §2, §3).
_target_: sweep.envs.observations.ObservationSet
name: no_wake
envs: [wagner, viscous]
