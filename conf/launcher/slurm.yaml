# @package _global_
# A SLURM job array through submitit. Runs resume exactly, so requeue on timeout is safe:
# signal_delay_s before the time limit SLURM sends USR2; the run takes a checkpoint at the
# next rollout boundary (within one episode; more if an evaluation is running), then
# submitit requeues the job (at most max_num_timeout times) and it resumes from there.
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
    signal_delay_s: 300
