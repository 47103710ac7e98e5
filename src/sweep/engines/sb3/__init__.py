"""The SB3 engine: TD3 or SAC built from ``conf/agent/td3.yaml`` / ``conf/agent/sac.yaml``,
trained by SB3's own ``learn`` with callbacks that hand its checkpoints to the run session."""
