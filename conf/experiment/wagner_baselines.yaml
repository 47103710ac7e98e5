# @package _global_
# Wagner baselines (docs/model.md §6): no control, the paper's LQG and our designed LQG, 1000
# smooth and 1000 impulsive episodes each (boxplots and single episodes):
#   python -m sweep.launch experiment=wagner_baselines -m
defaults:
  - override /env: wagner
  - override /disturbance: mixed
  - override /obs: no_wake
name: wagner_baselines
final_evals:
  - {disturbance: smooth, episodes: 1000, series: 3}
  - {disturbance: impulsive, episodes: 1000, series: 3}
hydra:
  sweeper:
    params:
      agent: none,lqg,lqg_designed
