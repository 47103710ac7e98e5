# @package _global_
# Wagner training curves (docs/model.md §6): {smooth, impulsive} × {no_wake, pressure, full_wake}
# × memory {1, 2}, TD3, ten seeds:
#   python -m sweep.launch experiment=wagner_curves -m seed=0-9
defaults:
  - override /env: wagner
  - override /agent: td3
name: wagner_curves
hydra:
  sweeper:
    params:
      disturbance: smooth,impulsive
      obs: no_wake,pressure,full_wake
      memory: 1,2
