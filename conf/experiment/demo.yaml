# @package _global_
# The demo (`make demo`): smoke-scale Wagner sweep, two observation sets × two seeds,
# trained on smooth disturbances with memory 2, final evaluations on smooth and impulsive.
# Baselines reuse it: `experiment=demo -m agent=none,lqg obs=no_wake seed=0`.
defaults:
  - override /env: wagner
  - override /disturbance: smooth
  - override /agent: td3
  - override /scale: smoke
name: demo
memory: 2
final_evals:
  - {disturbance: smooth, episodes: 100, series: 3}
  - {disturbance: impulsive, episodes: 100, series: 3}
hydra:
  sweeper:
    params:
      obs: no_wake,pressure
      seed: 0,1
