"""Config groups that build objects: one class plus one YAML file per option.

Every option file of the groups ``disturbance``, ``obs`` and ``agent`` (``conf/<group>/``)
names the constructor that builds it in ``_target_`` and holds its parameters as YAML
values, beside a few *metadata* keys that describe the option rather than configure it:

- ``name``: the option's name (as in the run folder's path);
- ``env`` (disturbances) or ``envs`` (observation sets, agents): the env(s) it fits;
- ``eval`` (disturbances): the checkpoint-evaluation disturbances of a cell trained on it;
- ``label`` (agents): the agent's label in the run folder's path; ``trained``: a learning agent
  (built with the env and the seed, then trained) rather than a fixed controller.

:func:`build` calls the constructor with the other keys plus the *context* the caller
injects (the env's ``n_steps`` and ``tau``, a controller's ``lift_index`` …; only the ones
the constructor accepts), so a YAML value can be overridden on the command line
(``obs.sensors=[-0.25,0,0.25,0.4]``) and an unknown key fails naming the allowed ones.
The allowed options of a group are whatever files exist (:func:`options`).
"""

from __future__ import annotations

import copy
import functools
import importlib
import inspect
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from sweep.config_errors import ConfigError

CONF_DIR = Path(__file__).resolve().parents[2] / "conf"
METADATA = ("name", "env", "envs", "eval", "label", "trained")
BUILT_GROUPS = ("disturbance", "obs", "agent")


def locate(target: str) -> Any:
    """The object a dotted path names (``package.module.Name``)."""
    module, _, attr = target.rpartition(".")
    try:
        return getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError, ValueError) as exc:
        raise ConfigError(f"_target_ {target!r} cannot be imported: {exc}") from None


def parameters(node: Mapping[str, Any]) -> dict[str, Any]:
    """The constructor keyword arguments of an option node (no metadata, no ``_…_`` keys)."""
    return {k: v for k, v in node.items() if k not in METADATA and not str(k).startswith("_")}


def build(node: Mapping[str, Any], **context: Any) -> Any:
    """Call ``node["_target_"]`` with the node's parameters and the accepted context.

    Context keys the constructor does not take are dropped; a parameter it does not take
    is a :class:`ConfigError` naming the option, the key and the allowed keys.
    """
    if "_target_" not in node:
        raise ConfigError(f"option {node.get('name', node)!r} has no _target_ to build")
    target = locate(str(node["_target_"]))
    kwargs = parameters(node)
    try:
        sig = inspect.signature(target)
    except (TypeError, ValueError):  # a builtin without a signature: pass everything
        return target(**context, **kwargs)
    accepted = sig.parameters
    takes_any = any(p.kind is p.VAR_KEYWORD for p in accepted.values())
    unknown = [k for k in kwargs if k not in accepted and not takes_any]
    if unknown:
        allowed = ", ".join(k for k in accepted if k not in context)
        raise ConfigError(
            f"{node.get('name', node['_target_'])}: unknown parameter(s) {', '.join(unknown)}; "
            f"{node['_target_']} takes: {allowed}"
        )
    ctx = {k: v for k, v in context.items() if (k in accepted or takes_any) and k not in kwargs}
    return target(**ctx, **kwargs)


def options(group: str) -> tuple[str, ...]:
    """The options of a config group: its YAML files (``default_for_*`` aliases excluded)."""
    return tuple(
        sorted(
            p.stem
            for p in (CONF_DIR / group).glob("*.yaml")
            if not p.stem.startswith("default_for_")
        )
    )


@functools.cache
def raw_option(group: str, name: str) -> dict[str, Any]:
    """An option file as written (interpolations unresolved), its same-group ``defaults``
    merged in (``p025.yaml`` extends ``proportional.yaml``)."""
    path = CONF_DIR / group / f"{name}.yaml"
    if not path.exists():
        raise ConfigError(f"unknown {group} {name!r}; allowed: {', '.join(options(group))}")
    data = yaml.safe_load(path.read_text()) or {}
    out: dict[str, Any] = {}
    for base in data.pop("defaults", []) or []:
        if isinstance(base, str) and base != "_self_":
            out.update(raw_option(group, base))
    out.update(data)
    return out


def fits(group: str, name: str, env: str) -> bool:
    """Whether option ``name`` of ``group`` fits ``env`` (its ``env``/``envs`` metadata)."""
    node = raw_option(group, name)
    envs = [node["env"]] if "env" in node else list(node.get("envs", [env]))
    return env in envs


def allowed_for(group: str, env: str) -> tuple[str, ...]:
    """The options of ``group`` that fit ``env``."""
    return tuple(o for o in options(group) if fits(group, o, env))


def resolve_option(root: Mapping[str, Any], group: str, name: str) -> dict[str, Any]:
    """Option ``name`` of ``group`` resolved in the context of a whole config ``root``.

    The option's interpolations (``${fidelity.smooth_amplitude}``, ``${forcing}`` …) take
    the root's values, so an evaluation disturbance gets the run's fidelity and forcing,
    whether ``root`` is a freshly composed config or a stored ``config.yaml``.
    """
    from omegaconf import DictConfig, OmegaConf  # noqa: PLC0415 (only the config layer)

    if OmegaConf.is_config(root):
        container = OmegaConf.to_container(root, resolve=False)
    else:
        container = copy.deepcopy(dict(root))
    ctx = OmegaConf.create(container)
    assert isinstance(ctx, DictConfig)
    ctx[group] = raw_option(group, name)
    resolved = OmegaConf.to_container(ctx[group], resolve=True)
    assert isinstance(resolved, dict)
    return {str(k): v for k, v in resolved.items()}


def default_root(env: str, fidelity: str = "paper", forcing: str | None = None) -> dict[str, Any]:
    """The parts of a root config that options interpolate (env, fidelity, forcing), at
    their files' values: the context of an option given by name outside a launch."""
    return {
        "env": raw_option("env", env),
        "fidelity": raw_option("fidelity", fidelity),
        "forcing": raw_option("forcing", forcing or "authors_code"),
    }


def check_fits(group: str, node: Mapping[str, Any], env: str) -> None:
    """A :class:`ConfigError` naming the allowed options if ``node`` does not fit ``env``."""
    envs = [node["env"]] if "env" in node else list(node.get("envs", [env]))
    if env not in envs:
        allowed = ", ".join(allowed_for(group, env))
        raise ConfigError(
            f"{group}={node.get('name')} is not available for env={env} "
            f"(it fits env={'/'.join(envs)}); allowed for env={env}: {allowed}"
        )
