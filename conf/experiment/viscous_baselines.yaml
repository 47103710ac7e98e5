# @package _global_
# Viscous baselines (docs/model.md §6): no control and proportional control with K_p = 0.25, 0.5,
# 0.75, 1.0, on 100 episodes each of one, two and three pulses and on the Table's
# representative and extreme episodes:
#   python -m sweep.launch experiment=viscous_baselines -m
defaults:
  - override /env: viscous
  - override /disturbance: two_pulses
  - override /obs: no_wake
name: viscous_baselines
memory: 4
final_evals:
  - {disturbance: one_pulse, episodes: 100, series: 0}
  - {disturbance: two_pulses, episodes: 100, series: 0}
  - {disturbance: three_pulses, episodes: 100, series: 0}
  - {disturbance: representative, episodes: 1, series: 1, vorticity: true}
  - {disturbance: extreme, episodes: 1, series: 1, vorticity: true}
hydra:
  sweeper:
    params:
      agent: none,p025,p050,p075,p100
