"""Gymnasium environments of the paper's POMDP, composed of model + disturbance +
observation set + reward + termination; memory is a wrapper.

``make_env(env="wagner", memory=2, **kwargs)`` builds one; gymnasium ids
``sweep/Wagner-v0`` (kwargs as :class:`WagnerEnvParams`, plus ``memory``) and
``sweep/Viscous-v0`` (kwargs as :class:`sweep.envs.viscous.ViscousEnvParams`, plus
``memory``, default 4). ``gymnasium.make_vec("sweep/Viscous-v0", num_envs=B,
vectorization_mode="vector_entry_point", **kwargs)`` gives the batched
:class:`sweep.envs.viscous_vector.ViscousVectorEnv` (torch; memory 4 by default).
"""

from __future__ import annotations

import gymnasium as gym

from sweep.config_errors import check_choice, check_positive_int
from sweep.envs.memory import MemoryWrapper
from sweep.envs.wagner import WagnerEnv, WagnerEnvParams

ENVS = ("wagner", "viscous")


def make_env(env: str = "wagner", memory: int = 1, **kwargs) -> gym.Env:
    """Build an env by name with its memory wrapper (memory = 1: no stacking)."""
    check_choice("env", env, ENVS)
    memory = check_positive_int("memory", memory, 1)
    if env == "wagner":
        base = WagnerEnv(**kwargs)
    else:
        from sweep.envs.viscous import ViscousEnv  # noqa: PLC0415 (heavy; only when asked)

        base = ViscousEnv(**kwargs)
    return MemoryWrapper(base, memory) if memory > 1 else base


def _wagner_entry(memory: int = 1, **kwargs) -> gym.Env:
    return make_env("wagner", memory=memory, **kwargs)


def _viscous_entry(memory: int = 4, **kwargs) -> gym.Env:
    return make_env("viscous", memory=memory, **kwargs)


def _viscous_vector_entry(num_envs: int, memory: int = 4, **kwargs):
    from sweep.envs.viscous_vector import ViscousVectorEnv  # noqa: PLC0415 (torch)

    return ViscousVectorEnv(num_envs, memory=memory, **kwargs)


if "sweep/Wagner-v0" not in gym.registry:
    gym.register("sweep/Wagner-v0", entry_point="sweep.envs:_wagner_entry", max_episode_steps=None)
if "sweep/Viscous-v0" not in gym.registry:
    gym.register(
        "sweep/Viscous-v0",
        entry_point="sweep.envs:_viscous_entry",
        vector_entry_point="sweep.envs:_viscous_vector_entry",
        max_episode_steps=None,
    )

__all__ = ["MemoryWrapper", "WagnerEnv", "WagnerEnvParams", "make_env"]
