"""Evaluation: episodes of any controller on an env spec at fixed seeds (Wagner batched,
viscous batched on torch, or plain gymnasium rollouts)."""
