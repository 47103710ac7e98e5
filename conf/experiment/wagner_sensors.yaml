# @package _global_
# Sensor placement (docs/studies.md): TD3 with memory 2 at quick scale, trained on the smooth
# disturbance, one cell per pressure layout (conf/obs/pressure_c*.yaml: one sensor at 10, 25,
# 50, 75 or 90 % chord; two at the paper's 50 and 75 % (obs=pressure) and at 10/90, 25/50,
# 25/75 %; three at 25, 50, 75 %) and the full-wake agent as the upper reference, each
# evaluated on 100 smooth and 100 impulsive episodes:
#   python -m sweep.launch experiment=wagner_sensors -m seed=0-2
# and the LQG reference on the same episodes (a baseline: no training):
#   python -m sweep.launch experiment=wagner_sensors agent=lqg obs=no_wake memory=1
defaults:
  - override /env: wagner
  - override /agent: td3
  - override /disturbance: smooth
  - override /obs: pressure
  - override /scale: quick
name: wagner_sensors
memory: 2
final_evals:
  - {disturbance: smooth, episodes: 100, series: 0}
  - {disturbance: impulsive, episodes: 100, series: 0}
hydra:
  sweeper:
    params:
      obs: pressure_c10,pressure_c25,pressure_c50,pressure_c75,pressure_c90,pressure,pressure_c10_c90,pressure_c25_c50,pressure_c25_c75,pressure_c25_c50_c75,full_wake
