# @package _global_
# The reference engine: one SB3 TD3 process per run, through the `launcher` group.
