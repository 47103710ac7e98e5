"""The population engine: P TD3 learners in one process, in lockstep, on batched envs.

Each member is exactly an SB3 TD3 run of its cell (docs/model.md §4) with its own
parameters, Adam, replay buffer and random streams; the members share only the shapes of
their tensors, so one batched forward/backward serves all of them. ``run_population``
trains P cells into their run folders (docs/run-folder.md).
"""
