# @package _global_
# Viscous training curves (docs/model.md §6): TD3 trained on one / two pulses, with and without
# pressure, memory 4, evaluated at every checkpoint on one, two and three pulses; then the
# final evaluations of the boxplots (10 episodes per policy) and the Table's two episodes:
#   python -m sweep.launch experiment=viscous_curves -m seed=0-9
defaults:
  - override /env: viscous
  - override /agent: td3
name: viscous_curves
memory: 4
final_evals:
  - {disturbance: one_pulse, episodes: 10, series: 0}
  - {disturbance: two_pulses, episodes: 10, series: 0}
  - {disturbance: three_pulses, episodes: 10, series: 0}
  - {disturbance: representative, episodes: 1, series: 1, vorticity: true}
  - {disturbance: extreme, episodes: 1, series: 1, vorticity: true}
hydra:
  sweeper:
    params:
      disturbance: one_pulse,two_pulses
      obs: no_wake,pressure
