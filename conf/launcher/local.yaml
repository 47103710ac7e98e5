# @package _global_
# One job after another in this process (Hydra's basic launcher).
defaults:
  - override /hydra/launcher: basic
