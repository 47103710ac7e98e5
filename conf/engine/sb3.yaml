# @package _global_
# The reference engine: one SB3 TD3 process per run, through the `launcher` group.
engine:
  name: sb3
  device: cpu
  precision: fp32
  max_population: 1
