"""Agents of a cell: the SB3 TD3 constructor arguments (SPEC §4) and the baselines."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from sweep.config import SweepConfig, env_spec
from sweep.controllers import make_controller
from sweep.rollouts import spec_lift_index


def td3_kwargs(cfg: SweepConfig) -> dict[str, Any]:
    """Keyword arguments of ``stable_baselines3.TD3`` for this cell (without ``env``).

    Every value of SPEC §4 is set explicitly: SB3 ≥ 2.3 changed the defaults of
    ``train_freq`` and ``gradient_steps``, and its target noise default is 0.2.
    """
    from stable_baselines3.common.noise import NormalActionNoise

    t = cfg.agent.td3
    freq, unit = t.train_freq
    return {
        "policy": t.policy,
        "learning_rate": t.learning_rate,
        "buffer_size": t.buffer_size,
        "learning_starts": t.learning_starts,
        "batch_size": t.batch_size,
        "tau": t.tau,
        "gamma": t.gamma,
        "train_freq": (int(freq), str(unit)),
        "gradient_steps": t.gradient_steps,
        "action_noise": NormalActionNoise(np.zeros(1), t.action_noise_std * np.ones(1)),
        "policy_delay": t.policy_delay,
        "target_policy_noise": t.target_policy_noise,
        "target_noise_clip": t.target_noise_clip,
        "policy_kwargs": {"net_arch": list(t.net_arch)},
        "replay_buffer_kwargs": {"handle_timeout_termination": True},
        "seed": cfg.seed,
        "device": "cpu",
        "verbose": 0,
    }


def make_td3(cfg: SweepConfig, env: gym.Env):
    from stable_baselines3 import TD3

    return TD3(env=env, **td3_kwargs(cfg))


def baseline_controller(cfg: SweepConfig):
    """The baseline controller of a cell (``agent`` none | lqg | lqg_designed | proportional)."""
    kw = {"gain": cfg.agent.gain} if cfg.agent.gain is not None else {}
    return make_controller(cfg.agent.name, spec_lift_index(env_spec(cfg)), **kw)
