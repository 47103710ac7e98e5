# @package _global_
# Impulse response with output-feedback control (docs/model.md §6): one ḧ impulse, LQG:
#   python -m sweep.launch experiment=wagner_responses
defaults:
  - override /env: wagner
  - override /disturbance: impulse
  - override /agent: lqg
name: wagner_responses
final_evals:
  - {disturbance: impulse, episodes: 1, series: 1}
