# @package _global_
# One job per core in parallel processes (torch threads = 1 per run).
defaults:
  - override /hydra/launcher: joblib
hydra:
  launcher:
    n_jobs: -1
    backend: loky
    prefer: processes
