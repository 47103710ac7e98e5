# @package _global_
# Wagner boxplots, RL part (docs/model.md §6): TD3 with full wake and memory 2 trained on smooth,
# impulsive and mixed disturbances, each evaluated on 100 smooth and 100 impulsive episodes:
#   python -m sweep.launch experiment=wagner_boxplots -m seed=0-9
defaults:
  - override /env: wagner
  - override /agent: td3
  - override /obs: full_wake
name: wagner_boxplots
memory: 2
final_evals:
  - {disturbance: smooth, episodes: 100, series: 3}
  - {disturbance: impulsive, episodes: 100, series: 3}
hydra:
  sweeper:
    params:
      disturbance: smooth,impulsive,mixed
