"""Structured-config schema of the launcher: every value typed, typos fail at composition.

The YAML groups under ``conf/`` fill these dataclasses (``conf/config.yaml`` links the
root to :class:`SweepConfig` through its defaults list). Only ``sweep.launch`` sees a
``DictConfig``; it converts it to these plain objects with ``OmegaConf.to_object``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from sweep.config_errors import ConfigError


@dataclass
class EnvConf:
    name: str = MISSING  # wagner | viscous
    kwargs: dict[str, Any] = field(default_factory=dict)  # constructor keyword arguments
    budget: dict[str, dict[str, int]] = field(default_factory=dict)  # per scale
    obs_allowed: list[str] = field(default_factory=list)
    default_memory: int = 1


@dataclass
class DisturbanceConf:
    name: str = MISSING
    env: str = MISSING  # the env it belongs to
    eval: list[str] = MISSING  # checkpoint-evaluation disturbances of a cell trained on it
    kwargs: dict[str, Any] = field(default_factory=dict)


@dataclass
class ObsConf:
    name: str = MISSING
    kwargs: dict[str, Any] = field(default_factory=dict)


@dataclass
class TD3Conf:
    """Exactly the SB3 ``TD3`` constructor arguments (SPEC §4); see training.agents."""

    policy: str = "MlpPolicy"
    net_arch: list[int] = field(default_factory=lambda: [400, 300])
    learning_rate: float = 1e-3
    buffer_size: int = 1_000_000
    learning_starts: int = 10_000
    batch_size: int = 256
    tau: float = 0.005
    gamma: float = 0.98
    train_freq: list[Any] = field(default_factory=lambda: [1, "episode"])
    gradient_steps: int = -1
    policy_delay: int = 2
    target_policy_noise: float = 0.1
    target_noise_clip: float = 0.5
    action_noise_std: float = 0.1


@dataclass
class AgentConf:
    name: str = MISSING  # td3 | none | lqg | lqg_designed | proportional
    label: str = MISSING  # as in the run folder's path
    gain: float | None = None  # proportional control
    td3: TD3Conf | None = None


@dataclass
class ScaleConf:
    name: str = MISSING  # smoke | quick | paper
    eval_every: int = MISSING
    eval_episodes: int = 10
    learning_starts: int = 10_000


@dataclass
class FidelityConf:
    name: str = MISSING  # paper | authors_code
    target_policy_noise: float = 0.1


@dataclass
class FinalEvalConf:
    disturbance: str = MISSING
    episodes: int = 10
    series: int = 3
    terminate_on_lift: bool = False
    vorticity: bool = False


@dataclass
class SweepConfig:
    env: EnvConf = MISSING
    disturbance: DisturbanceConf = MISSING
    obs: ObsConf = MISSING
    memory: int = 1
    agent: AgentConf = MISSING
    scale: ScaleConf = MISSING
    fidelity: FidelityConf = MISSING
    seed: int = 0
    name: str = "default"
    runs_dir: str = "runs"
    total_steps: int = 0
    torch_threads: int = 1
    keep_every: int = 100_000  # keep the checkpoints at multiples of this (and the latest)
    keep_replay_buffer: bool = False  # keep the last resume checkpoint when done (to extend)
    lock_wait: float = 0.0  # seconds to wait for a run folder another launch holds
    progress: str = "auto"  # auto (bar on a terminal, log lines otherwise) | bar | log | off
    final_evals: list[FinalEvalConf] = field(default_factory=list)
    eval_seed_base: int = 1_000_000
    final_seed_base: int = 2_000_000


def register() -> None:
    ConfigStore.instance().store(name="sweep_schema", node=SweepConfig)


# ---------------------------------------------------------------------------------------------
# Validation: every value a launch can reject, checked before any folder exists.
# Each failure is one line: the key, the bad value and what is allowed.
# ---------------------------------------------------------------------------------------------
PROGRESS = ("auto", "bar", "log", "off")


def _reject(key: str, value: Any, allowed: str) -> ConfigError:
    return ConfigError(f"{key}={value} is not allowed; allowed: {allowed}")


def _at_least(key: str, value: Any, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise _reject(key, value, f"an integer ≥ {minimum}")


def check_runs_dir(runs_dir: str) -> None:
    """``runs_dir`` must be a folder this process can create run folders in (or make)."""
    import os
    import tempfile
    from pathlib import Path

    path = Path(runs_dir).absolute()
    base = path
    while not base.exists() and base != base.parent:
        base = base.parent
    if not base.is_dir():
        what = "is a file" if base == path else f"is under the file {base}"
        raise _reject("runs_dir", runs_dir, f"a folder (it {what})")
    try:  # the only reliable test of writability (root passes os.access checks)
        os.rmdir(tempfile.mkdtemp(prefix=".sweep-probe-", dir=base))
    except OSError as err:
        raise _reject(
            "runs_dir", runs_dir, f"a folder this user can write in ({base}: {err.strerror})"
        ) from None


def validate(
    cfg: SweepConfig,
    disturbances: dict[str, list[str]] | None = None,
    agents: dict[str, list[str]] | None = None,
) -> None:
    """Every check Hydra's types cannot do: ranges, and options that do not fit the env.

    ``disturbances`` / ``agents`` (env name → option names, from ``conf/``) only serve to
    list the allowed values in the messages.
    """
    env = cfg.env.name
    if cfg.disturbance.env != env:
        allowed = ", ".join((disturbances or {}).get(env, [])) or f"a disturbance of env={env}"
        raise ConfigError(
            f"disturbance={cfg.disturbance.name} belongs to env={cfg.disturbance.env}, "
            f"not env={env}; allowed: {allowed}"
        )
    if cfg.env.obs_allowed and cfg.obs.name not in cfg.env.obs_allowed:
        raise ConfigError(
            f"obs={cfg.obs.name} is not available for env={env}; "
            f"allowed: {', '.join(cfg.env.obs_allowed)}"
        )
    if cfg.agent.name in ("lqg", "lqg_designed") and env != "wagner":
        allowed = ", ".join((agents or {}).get(env, [])) or "td3, none, proportional"
        raise ConfigError(
            f"agent={cfg.agent.name} is designed for env=wagner, not env={env}; allowed: {allowed}"
        )
    if cfg.agent.name == "td3" and cfg.agent.td3 is None:
        raise ConfigError("agent=td3 needs its td3 settings")
    _at_least("memory", cfg.memory, 1)
    _at_least("seed", cfg.seed, 0)
    _at_least("total_steps", cfg.total_steps, 1 if cfg.agent.name == "td3" else 0)
    _at_least("torch_threads", cfg.torch_threads, 1)
    _at_least("keep_every", cfg.keep_every, 0)
    _at_least("scale.eval_every", cfg.scale.eval_every, 1)
    _at_least("scale.eval_episodes", cfg.scale.eval_episodes, 1)
    _at_least("scale.learning_starts", cfg.scale.learning_starts, 0)
    _at_least("eval_seed_base", cfg.eval_seed_base, 0)
    _at_least("final_seed_base", cfg.final_seed_base, 0)
    if cfg.agent.td3 is not None:
        _at_least("agent.td3.batch_size", cfg.agent.td3.batch_size, 1)
        _at_least("agent.td3.buffer_size", cfg.agent.td3.buffer_size, 1)
    for i, fe in enumerate(cfg.final_evals):
        _at_least(f"final_evals[{i}].episodes", fe.episodes, 1)
        _at_least(f"final_evals[{i}].series", fe.series, 0)
    if not cfg.lock_wait >= 0:
        raise _reject("lock_wait", cfg.lock_wait, "seconds ≥ 0")
    if cfg.progress not in PROGRESS:
        raise _reject("progress", cfg.progress, ", ".join(PROGRESS))
    if not cfg.name or "/" in cfg.name:
        raise _reject("name", repr(cfg.name), "a non-empty folder name without '/'")
    check_runs_dir(cfg.runs_dir)


# ---------------------------------------------------------------------------------------------
def env_spec(cfg: SweepConfig, disturbance: str | None = None, **extra: Any) -> dict[str, Any]:
    """The plain env spec (see sweep.rollouts) of a cell, optionally on another disturbance."""
    spec = {"env": cfg.env.name, "memory": cfg.memory, **cfg.env.kwargs}
    spec.update(obs=cfg.obs.name, **cfg.obs.kwargs)
    spec.update(disturbance=disturbance or cfg.disturbance.name, fidelity=cfg.fidelity.name)
    if disturbance is None or disturbance == cfg.disturbance.name:
        spec.update(cfg.disturbance.kwargs)
    spec.update(extra)
    return spec


def cell(cfg: SweepConfig) -> dict[str, Any]:
    """The flat keys of docs/run-folder.md."""
    return {
        "name": cfg.name,
        "env": cfg.env.name,
        "disturbance": cfg.disturbance.name,
        "obs": cfg.obs.name,
        "memory": cfg.memory,
        "agent": cfg.agent.label,
        "gain": cfg.agent.gain,
        "fidelity": cfg.fidelity.name,
        "scale": cfg.scale.name,
        "seed": cfg.seed,
        "total_steps": cfg.total_steps if cfg.agent.name == "td3" else 0,
        "eval_disturbances": list(cfg.disturbance.eval),
    }


def cell_dir(cfg: SweepConfig) -> str:
    """``<name>/<env>__<disturbance>__<obs>__m<memory>__<agent>/seed_<seed>``."""
    c = cell(cfg)
    key = f"{c['env']}__{c['disturbance']}__{c['obs']}__m{c['memory']}__{c['agent']}"
    return f"{c['name']}/{key}/seed_{c['seed']}"
