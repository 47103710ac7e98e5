# @package _global_
# The demo (`make demo`): the paper's best Wagner cell (full wake, memory 2, trained on
# smooth disturbances), TD3 with the paper's settings and nets, two seeds × 12 000 steps
# (random actions for the first 2 000, a checkpoint evaluation every 2 000), then 200 smooth
# and 100 impulsive final episodes per seed. Long enough to match or beat the paper's LQG on
# smooth episodes; one seed per core (its cost on your host: python -m analysis costs
# --runs runs/demo).
# Baselines reuse it: `experiment=demo -m agent=none,lqg obs=no_wake seed=0`.
defaults:
  - override /env: wagner
  - override /disturbance: smooth
  - override /obs: full_wake
  - override /agent: td3
  - override /scale: quick
name: demo
memory: 2
total_steps: 12000
scale:
  eval_every: 2000
  learning_starts: 2000
final_evals:
  - {disturbance: smooth, episodes: 200, series: 3}
  - {disturbance: impulsive, episodes: 100, series: 3}
hydra:
  sweeper:
    params:
      seed: 0,1
