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
    progress: str = "auto"  # auto (bar on a terminal, log lines otherwise) | bar | log | off
    final_evals: list[FinalEvalConf] = field(default_factory=list)
    eval_seed_base: int = 1_000_000
    final_seed_base: int = 2_000_000


def register() -> None:
    ConfigStore.instance().store(name="sweep_schema", node=SweepConfig)


PROGRESS = ("auto", "bar", "log", "off")


def validate(cfg: SweepConfig) -> None:
    """Cross-group checks Hydra cannot do: options that do not fit the chosen env."""
    env = cfg.env.name
    if cfg.disturbance.env != env:
        raise ConfigError(
            f"disturbance={cfg.disturbance.name} belongs to env={cfg.disturbance.env}, "
            f"not env={env}"
        )
    if cfg.env.obs_allowed and cfg.obs.name not in cfg.env.obs_allowed:
        allowed = ", ".join(cfg.env.obs_allowed)
        raise ConfigError(f"obs={cfg.obs.name} is not available for env={env}; allowed: {allowed}")
    if cfg.agent.name in ("lqg", "lqg_designed") and env != "wagner":
        raise ConfigError(f"agent={cfg.agent.name} is designed for env=wagner, not env={env}")
    if cfg.agent.name == "td3" and cfg.agent.td3 is None:
        raise ConfigError("agent=td3 needs its td3 settings")
    if cfg.agent.name == "td3" and cfg.total_steps < 1:
        raise ConfigError(f"total_steps must be ≥ 1 for agent=td3, got {cfg.total_steps}")
    if cfg.progress not in PROGRESS:
        raise ConfigError(f"unknown progress {cfg.progress!r}; allowed: {', '.join(PROGRESS)}")
    if cfg.memory < 1:
        raise ConfigError(f"memory must be ≥ 1, got {cfg.memory}")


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
