"""Engines: what trains a cell's agent through its run session — ``sb3`` (one SB3 process
per run, the reference) and ``population`` (many TD3 members per process)."""
