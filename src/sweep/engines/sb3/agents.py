"""The learning agents of a cell: SB3 TD3 (``conf/agent/td3.yaml``) and SAC
(``conf/agent/sac.yaml``).

The hyper-parameters live in those YAML files (docs/model.md §4); their keys are the SB3
constructor arguments, so this module only turns what YAML cannot spell (``train_freq`` as
a tuple, TD3's action noise object) into SB3's types. An agent's ``algorithm`` key (default
``TD3``) names the SB3 class that loads its saved models (:func:`algorithm_class`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np

if TYPE_CHECKING:
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

#: The SB3 classes an agent's ``algorithm`` key may name.
ALGORITHMS = ("TD3", "SAC")


def algorithm_class(name: str = "TD3") -> type[OffPolicyAlgorithm]:
    """The SB3 class ``name`` (an agent option's ``algorithm``, ``TD3`` when absent)."""
    import stable_baselines3  # noqa: PLC0415

    if name not in ALGORITHMS:
        raise ValueError(f"agent.algorithm={name} is not allowed; allowed: {', '.join(ALGORITHMS)}")
    return getattr(stable_baselines3, name)


def sb3_kwargs(seed: int, train_freq: Any, **params: Any) -> dict[str, Any]:
    """Keyword arguments of an SB3 off-policy algorithm (without ``env``) from the YAML
    values: ``train_freq`` as SB3's tuple, the seed, CPU and no console output."""
    freq, unit = train_freq
    kw = {k: _plain(v) for k, v in params.items()}
    kw.update(train_freq=(int(freq), str(unit)), seed=seed)
    kw.setdefault("device", "cpu")
    kw.setdefault("verbose", 0)
    return kw


def sb3_td3_kwargs(
    seed: int, action_noise_std: float, train_freq: Any, **params: Any
) -> dict[str, Any]:
    """Keyword arguments of ``stable_baselines3.TD3`` (without ``env``) from the YAML values.

    Every value of docs/model.md §4 is set explicitly: SB3 ≥ 2.3 changed the defaults of
    ``train_freq`` and ``gradient_steps``, and its target noise default is 0.2. The
    exploration noise is N(0, action_noise_std²) on the action.
    """
    from stable_baselines3.common.noise import NormalActionNoise  # noqa: PLC0415

    kw = sb3_kwargs(seed, train_freq, **params)
    kw["action_noise"] = NormalActionNoise(np.zeros(1), action_noise_std * np.ones(1))
    return kw


def make_td3(env: gym.Env, seed: int, **params: Any):
    """A ``stable_baselines3.TD3`` on ``env`` (the constructor of conf/agent/td3.yaml)."""
    from stable_baselines3 import TD3  # noqa: PLC0415

    return TD3(env=env, **sb3_td3_kwargs(seed, **params))


def make_sac(env: gym.Env, seed: int, **params: Any):
    """A ``stable_baselines3.SAC`` on ``env`` (the constructor of conf/agent/sac.yaml).

    SAC explores through its stochastic policy a = tanh(u), u ~ N(μ(o), σ(o)²), so it takes
    no action noise; the entropy coefficient α = exp(log α) is learnt towards the target
    entropy (``ent_coef: auto``, ``target_entropy: auto`` = −dim(a) = −1).
    """
    from stable_baselines3 import SAC  # noqa: PLC0415

    return SAC(env=env, **sb3_kwargs(seed, **params))


def td3_kwargs(cell: Any) -> dict[str, Any]:
    """The SB3 ``TD3`` keyword arguments of a cell (a ``Cell`` or its config; without
    ``env``)."""
    return sb3_td3_kwargs(cell.seed, **cell.agent.params)


def sac_kwargs(cell: Any) -> dict[str, Any]:
    """The SB3 ``SAC`` keyword arguments of a cell (a ``Cell`` or its config; without
    ``env``)."""
    return sb3_kwargs(cell.seed, **cell.agent.params)


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value
