"""Gymnasium environments of the paper's POMDP, composed of model + disturbance +
observation set + reward + termination; memory is a wrapper (docs/model.md §1).

``make_env(env="wagner", memory=2, disturbance="smooth", obs="pressure", **kwargs)`` builds
one: ``disturbance`` and ``obs`` are option names of ``conf/disturbance`` and ``conf/obs``
(resolved with the env's and ``fidelity``'s defaults), config nodes with a ``_target_``,
or built objects; ``kwargs`` are the env's constants (:class:`WagnerEnvParams`,
:class:`sweep.envs.viscous.ViscousEnvParams`). Gymnasium ids ``sweep/Wagner-v0`` and
``sweep/Viscous-v0`` (memory 4 by default) take the same arguments;
``gymnasium.make_vec("sweep/Viscous-v0", num_envs=B, vectorization_mode="vector_entry_point",
**kwargs)`` gives the batched :class:`sweep.envs.viscous_vector.ViscousVectorEnv` (torch).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym

from sweep.config_errors import ConfigError, check_choice, check_positive_int
from sweep.envs.memory import MemoryWrapper
from sweep.envs.wagner import WagnerEnv, WagnerEnvParams

ENVS = ("wagner", "viscous")
DEFAULT_DISTURBANCE = {"wagner": "smooth", "viscous": "two_pulses"}


def option_node(
    group: str, option: str | Mapping[str, Any], env: str, fidelity: str, forcing: str | None
) -> dict[str, Any]:
    """The config node of ``option`` (a name is resolved with the env's defaults)."""
    if not isinstance(option, str):
        return dict(option)
    from sweep.components import (  # noqa: PLC0415
        allowed_for,
        check_fits,
        default_root,
        options,
        raw_option,
        resolve_option,
    )

    if option not in options(group):
        allowed = ", ".join(allowed_for(group, env))
        raise ConfigError(f"unknown {group} {option!r} for env={env}; allowed: {allowed}")
    check_fits(group, raw_option(group, option), env)
    return resolve_option(default_root(env, fidelity, forcing), group, option)


def make_disturbance(
    name: str,
    env: str = "wagner",
    fidelity: str = "paper",
    forcing: str | None = None,
    **params: Any,
) -> Any:
    """The disturbance of ``conf/disturbance/<name>.yaml`` for ``env``, its YAML parameters
    updated with ``params`` (the env's n_steps and τ at their defaults)."""
    node = {**option_node("disturbance", name, env, fidelity, forcing), **params}
    return build_parts(env, node, "no_wake", fidelity, forcing)[0]


def make_obs(name: str, env: str = "wagner", fidelity: str = "paper", **params: Any) -> Any:
    """The observation set of ``conf/obs/<name>.yaml`` for ``env``, updated with ``params``."""
    node = {**option_node("obs", name, env, fidelity, None), **params}
    return build_parts(env, "none", node, fidelity)[1]


def build_parts(
    env: str,
    disturbance: Any,
    obs: Any,
    fidelity: str = "paper",
    forcing: str | None = None,
    **kwargs: Any,
) -> tuple[Any, Any]:
    """(disturbance, observation set) objects for an env with constants ``kwargs``."""
    from sweep.components import build, check_fits  # noqa: PLC0415

    if env == "viscous":
        from sweep.envs.viscous import ViscousEnvParams  # noqa: PLC0415

        vp = ViscousEnvParams(**kwargs)
        sp = vp.solver_params()
        context = dict(n_steps=vp.n_steps, tau=vp.tau, xlim=sp.xlim, ylim=sp.ylim)
    else:
        wp = WagnerEnvParams(fidelity=fidelity, **kwargs)
        context = dict(n_steps=wp.n_steps, tau=wp.tau)
    parts = []
    for group, option in (("disturbance", disturbance), ("obs", obs)):
        if option is None or isinstance(option, str | Mapping):
            name = option or (DEFAULT_DISTURBANCE[env] if group == "disturbance" else "no_wake")
            node = option_node(group, name, env, fidelity, forcing)
            check_fits(group, node, env)
            parts.append(build(node, env=env, **context))
        else:
            parts.append(option)
    return parts[0], parts[1]


def make_env(
    env: str = "wagner",
    memory: int = 1,
    disturbance: Any = None,
    obs: Any = None,
    fidelity: str = "paper",
    forcing: str | None = None,
    **kwargs: Any,
) -> gym.Env:
    """Build an env by name with its memory wrapper (memory = 1: no stacking)."""
    check_choice("env", env, ENVS)
    memory = check_positive_int("memory", memory, 1)
    dist, obs_set = build_parts(env, disturbance, obs, fidelity, forcing, **kwargs)
    if env == "wagner":
        base: gym.Env = WagnerEnv(dist, obs_set, fidelity=fidelity, **kwargs)
    else:
        from sweep.envs.viscous import ViscousEnv  # noqa: PLC0415 (heavy; only when asked)

        base = ViscousEnv(dist, obs_set, **kwargs)
    return MemoryWrapper(base, memory) if memory > 1 else base


def _wagner_entry(memory: int = 1, **kwargs: Any) -> gym.Env:
    return make_env("wagner", memory=memory, **kwargs)


def _viscous_entry(memory: int = 4, **kwargs: Any) -> gym.Env:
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

__all__ = [
    "MemoryWrapper",
    "WagnerEnv",
    "WagnerEnvParams",
    "build_parts",
    "make_disturbance",
    "make_env",
    "make_obs",
]
