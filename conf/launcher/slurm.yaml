# @package _global_
# A SLURM job array through submitit. Runs are resumable, so requeue on timeout is safe:
# a requeued job resumes from its latest checkpoint.
defaults:
  - override /hydra/launcher: submitit_slurm
hydra:
  launcher:
    submitit_folder: ${hydra.sweep.dir}/.submitit/%j
    timeout_min: 1440
    cpus_per_task: 1
    mem_gb: 4
    tasks_per_node: 1
    nodes: 1
    partition: null
    array_parallelism: 64
    max_num_timeout: 5
