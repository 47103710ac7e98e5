"""The ledger: run folders, their lock, identity, signals, checkpoints, final evaluations
and the run session that owns a run's lifecycle whatever engine trains it."""
