"""The learning agent of a cell: SB3 TD3 built from ``conf/agent/td3.yaml``.

The TD3 hyper-parameters live in that one YAML file (docs/model.md §4); its keys are
``stable_baselines3.TD3`` constructor arguments, so this module only turns the two that
YAML cannot spell (``train_freq`` as a tuple, the action noise object) into SB3's types.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np


def sb3_td3_kwargs(
    seed: int, action_noise_std: float, train_freq: Any, **params: Any
) -> dict[str, Any]:
    """Keyword arguments of ``stable_baselines3.TD3`` (without ``env``) from the YAML values.

    Every value of docs/model.md §4 is set explicitly: SB3 ≥ 2.3 changed the defaults of
    ``train_freq`` and ``gradient_steps``, and its target noise default is 0.2.
    """
    from stable_baselines3.common.noise import NormalActionNoise  # noqa: PLC0415

    freq, unit = train_freq
    kw = {k: _plain(v) for k, v in params.items()}
    kw.update(
        train_freq=(int(freq), str(unit)),
        action_noise=NormalActionNoise(np.zeros(1), action_noise_std * np.ones(1)),
        seed=seed,
    )
    kw.setdefault("device", "cpu")
    kw.setdefault("verbose", 0)
    return kw


def make_td3(env: gym.Env, seed: int, **params: Any):
    """A ``stable_baselines3.TD3`` on ``env`` (the constructor of conf/agent/td3.yaml)."""
    from stable_baselines3 import TD3  # noqa: PLC0415

    return TD3(env=env, **sb3_td3_kwargs(seed, **params))


def td3_kwargs(cell: Any) -> dict[str, Any]:
    """The SB3 ``TD3`` keyword arguments of a cell (a ``Cell`` or its config; without
    ``env``)."""
    return sb3_td3_kwargs(cell.seed, **cell.agent.params)


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value
