# @package _global_
# The SLURM code path (submitit) run on this machine: for tests and dry runs.
defaults:
  - override /hydra/launcher: submitit_local
hydra:
  launcher:
    submitit_folder: ${hydra.sweep.dir}/.submitit/%j
    timeout_min: 60
    cpus_per_task: 1
    mem_gb: 4
    tasks_per_node: 1
    nodes: 1
