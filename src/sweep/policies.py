"""Published policies: the actor of a trained run as weights plus constructor arguments, its
model card, and :func:`load` (docs/policies.md).

A run folder's ``model.zip`` holds the whole TD3/SAC state (actor, critics, their targets,
optimisers). What its deterministic actions need is the actor alone: ``policy/`` holds its
weights in ``policy.safetensors`` (float32, no pickle) and, in ``policy.json``, the SB3
class that takes them (``stable_baselines3.td3.policies.Actor``), its constructor arguments
and the observation and action spaces. SB3's own ``Actor`` built from those arguments and
given those weights acts bit for bit as the trained model. ``README.md`` beside them is the
model card (front matter as the Hugging Face SB3 cards have it).
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from sweep.base.config_errors import ConfigError

#: the published policy's folder inside a run folder, and its files
POLICY_DIR = "policy"
WEIGHTS = "policy.safetensors"
POLICY_JSON = "policy.json"
CARD = "README.md"
FORMAT = "sweep-policy/1"
#: gymnasium ids by env name (registered by ``import sweep``)
ENV_IDS = {"wagner": "sweep/Wagner-v0", "viscous": "sweep/Viscous-v0"}
#: the constructor arguments of an SB3 actor kept in ``policy.json`` (the others are objects
#: rebuilt from it: the spaces, the activation and the features extractor)
_PLAIN = (
    "net_arch",
    "features_dim",
    "normalize_images",
    "use_sde",
    "log_std_init",
    "full_std",
    "use_expln",
    "clip_mean",
)


# -- spaces and classes as JSON ---------------------------------------------------------------
def _floats(values: np.ndarray) -> list[Any]:
    """Floats as JSON takes them: ±inf as the strings ``"inf"``/``"-inf"``."""
    return [float(v) if math.isfinite(v) else ("inf" if v > 0 else "-inf") for v in values.flat]


def box_json(space: Any) -> dict[str, Any]:
    """A gymnasium ``Box`` as plain JSON (exact: float32 bounds are exact as float64)."""
    from gymnasium import spaces  # noqa: PLC0415

    if not isinstance(space, spaces.Box):
        raise ConfigError(f"only Box spaces are published, not {type(space).__name__}")
    return {
        "type": "Box",
        "shape": list(space.shape),
        "dtype": str(space.dtype),
        "low": _floats(space.low),
        "high": _floats(space.high),
    }


def box_of(data: Mapping[str, Any]) -> Any:
    """The ``Box`` of :func:`box_json`'s output."""
    from gymnasium import spaces  # noqa: PLC0415

    shape = tuple(data["shape"])
    dtype = np.dtype(data["dtype"])
    low = np.array([float(v) for v in data["low"]], dtype=dtype).reshape(shape)
    high = np.array([float(v) for v in data["high"]], dtype=dtype).reshape(shape)
    return spaces.Box(low=low, high=high, shape=shape, dtype=dtype)


def _dotted(obj: Any) -> str:
    return f"{obj.__module__}.{obj.__qualname__}"


def _import(dotted: str) -> Any:
    module, _, name = dotted.rpartition(".")
    return getattr(importlib.import_module(module), name)


# -- export ------------------------------------------------------------------------------------
def actor_spec(actor: Any, algorithm: str) -> dict[str, Any]:
    """``policy.json`` of an SB3 actor (without the weights' hash)."""
    params = actor._get_constructor_parameters()
    extractor = params.get("features_extractor")
    if extractor is None or type(extractor).__name__ != "FlattenExtractor":
        raise ConfigError(
            f"only actors with SB3's FlattenExtractor are published, not {type(extractor)}"
        )
    return {
        "format": FORMAT,
        "algorithm": algorithm,
        "sb3_class": _dotted(type(actor)),
        "observation_space": box_json(params["observation_space"]),
        "action_space": box_json(params["action_space"]),
        "kwargs": {
            **{k: params[k] for k in _PLAIN if k in params},
            "activation_fn": _dotted(params["activation_fn"]),
            "features_extractor_class": _dotted(type(extractor)),
        },
    }


def export(model_zip: str | Path, algorithm: str = "TD3") -> dict[str, bytes]:
    """``{file name: bytes}`` of the published policy of a saved SB3 model: the actor's
    weights (``policy.safetensors``) and ``policy.json``. Deterministic: the same model
    gives the same bytes."""
    import stable_baselines3  # noqa: PLC0415
    from safetensors.torch import save  # noqa: PLC0415

    model = getattr(stable_baselines3, algorithm).load(model_zip, device="cpu")
    actor = model.policy.actor
    state = {k: v.detach().cpu().contiguous() for k, v in actor.state_dict().items()}
    # one metadata key: safetensors writes its metadata map in an order that differs from
    # process to process, so two keys would make the same policy's bytes differ by run
    # (the class is in policy.json)
    weights = save(state, metadata={"format": FORMAT})
    spec = actor_spec(actor, algorithm)
    spec["weights"] = {"file": WEIGHTS, "sha256": hashlib.sha256(weights).hexdigest()}
    spec["weights"]["bytes"] = len(weights)
    return {WEIGHTS: weights, POLICY_JSON: (json.dumps(spec, indent=2) + "\n").encode()}


# -- load --------------------------------------------------------------------------------------
def sb3_actor(folder: str | Path) -> Any:
    """The SB3 actor of a ``policy/`` folder: its class from ``policy.json``, built with
    its constructor arguments, the weights loaded (exactly what a user can do by hand)."""
    from safetensors.torch import load_file  # noqa: PLC0415

    folder = Path(folder)
    spec = json.loads((folder / POLICY_JSON).read_text())
    if spec.get("format") != FORMAT:
        got = spec.get("format")
        raise ConfigError(f"{folder / POLICY_JSON}: format {got!r}, expected {FORMAT}")
    obs_space, act_space = box_of(spec["observation_space"]), box_of(spec["action_space"])
    kw = dict(spec["kwargs"])
    extractor = _import(kw.pop("features_extractor_class"))(obs_space)
    kw["activation_fn"] = _import(kw["activation_fn"])
    actor = _import(spec["sb3_class"])(obs_space, act_space, features_extractor=extractor, **kw)
    actor.load_state_dict(load_file(folder / spec["weights"]["file"]))
    actor.set_training_mode(False)
    return actor


def policy_folder(path: str | Path) -> tuple[Path, Path]:
    """(run folder, its ``policy/``) of a run folder or of its ``policy/`` folder."""
    path = Path(path)
    if (path / POLICY_JSON).is_file():
        return path.parent, path
    if (path / POLICY_DIR / POLICY_JSON).is_file():
        return path, path / POLICY_DIR
    raise ConfigError(
        f"policy={path} holds no published policy ({POLICY_DIR}/{POLICY_JSON}); a published run "
        "folder or its policy/ folder is expected (python -m analysis publish writes them)"
    )


@dataclasses.dataclass
class Policy:
    """A published policy: SB3's ``predict``, the :class:`~sweep.cell.compose.Cell` it was
    trained in, and that cell's env (:meth:`make_env`)."""

    actor: Any  # the SB3 actor (stable_baselines3.td3.policies.Actor)
    cell: Any  # sweep.cell.compose.Cell
    run: Path  # the (published) run folder
    folder: Path  # its policy/ folder
    spec: dict[str, Any]  # policy.json
    card: dict[str, Any] = dataclasses.field(default_factory=dict)  # the card's front matter

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """SB3's ``predict`` (deterministic: the actor's action)."""
        return self.actor.predict(observation, state, episode_start, deterministic)

    def reset(self, n_envs: int = 1) -> None:
        """The controller interface of :mod:`sweep.controllers` (no internal state)."""

    def make_env(self, disturbance: str | None = None, perturb: str = "eval", **extra: Any):
        """The gymnasium env of its cell (default: on its training disturbance, with the
        evaluation's perturbations, as its final evaluations ran)."""
        return self.cell.make_env(disturbance, perturb, **extra)

    @property
    def env_id(self) -> str:
        return ENV_IDS[self.cell.env]


def load(
    path: str | Path, disturbances: tuple[str, ...] = (), final_evals: tuple[Any, ...] = ()
) -> Policy:
    """The published policy of a run folder (or of its ``policy/`` folder), with its cell
    rebuilt from the run's ``config.yaml`` (``disturbances`` and ``final_evals`` composed
    too: :func:`sweep.ledger.final.run_cell_of`)."""
    from sweep.ledger.final import run_cell_of  # noqa: PLC0415

    run, folder = policy_folder(path)
    spec = json.loads((folder / POLICY_JSON).read_text())
    card = read_card(folder / CARD) if (folder / CARD).is_file() else {}
    cell = run_cell_of(run, disturbances, final_evals)
    return Policy(sb3_actor(folder), cell, run, folder, spec, card)


# -- the model card ----------------------------------------------------------------------------
def env_kwargs(cell: Any) -> dict[str, Any]:
    """The ``gymnasium.make(ENV_IDS[env], **env_kwargs)`` options of a cell's env: memory,
    disturbance and observation set by option name, and its constants."""
    out: dict[str, Any] = {
        "memory": cell.memory,
        "disturbance": cell.disturbance,
        "obs": cell.config.obs.name,
    }
    out.update(cell.constants)
    if cell.env == "viscous" and cell.config.forcing is not None:
        out.setdefault("forcing", cell.config.forcing.name)
    return out


def return_stats(returns: Any) -> dict[str, Any]:
    """episodes, mean, std (ddof 0), median, min and max of episode returns."""
    r = np.asarray(returns, dtype=float)
    return {
        "episodes": int(r.size),
        "mean": float(np.mean(r)),
        "std": float(np.std(r)),
        "median": float(np.median(r)),
        "min": float(np.min(r)),
        "max": float(np.max(r)),
    }


def final_returns(run: Path) -> list[dict[str, Any]]:
    """One row per complete ``final/<label>/`` of a run (it has ``meta.json``): label,
    :func:`return_stats` of its ``episodes.csv``, first episode seed and checkpoint step."""
    import csv  # noqa: PLC0415

    rows = []
    for label in sorted(d for d in (run / "final").glob("*/") if (d / "meta.json").is_file()):
        with open(label / "episodes.csv", newline="") as fh:
            returns = [float(r["return"]) for r in csv.DictReader(fh)]
        meta = json.loads((label / "meta.json").read_text())
        rows.append(
            {
                "label": label.name,
                **return_stats(returns),
                "first_seed": meta.get("first_seed"),
                "checkpoint_step": meta.get("checkpoint_step"),
            }
        )
    return rows


TABLE_HEAD = (
    "| evaluation | episodes | mean | std | median | min | max |",
    "|---|---:|---:|---:|---:|---:|---:|",
)


def table_row(label: str, stats: Mapping[str, Any]) -> str:
    """One row of the return table (4 decimals)."""
    cells = [f"{stats[k]:.4f}" for k in ("mean", "std", "median", "min", "max")]
    return f"| {label} | {stats['episodes']} | " + " | ".join(cells) + " |"


def return_table(rows: list[tuple[str, Any]]) -> str:
    """The return table (markdown) of ``[(label, returns), …]``, as the model card has it."""
    return "\n".join([*TABLE_HEAD, *(table_row(lab, return_stats(r)) for lab, r in rows)])


def host_class(status: Mapping[str, Any]) -> str:
    """``<CPU model> (<ISA>)`` of the host that trained a run (``status.json``'s ``cpu``)."""
    cpu = status.get("cpu") or {}
    return f"{cpu.get('model', 'unknown')} ({cpu.get('isa', '?')})"


def this_host_class() -> str:
    """:func:`host_class` of this machine."""
    from sweep.ledger.host import cpu_info  # noqa: PLC0415

    return host_class({"cpu": cpu_info()})


RL = "reinforcement-learning"


def card_metadata(
    run: Path, cell: Any, spec: Mapping[str, Any], command: str | None = None
) -> dict[str, Any]:
    """The YAML front matter of a policy's model card (module docstring); ``command``:
    the training command (default: the run's ``command.txt``)."""
    status = json.loads((run / "status.json").read_text())
    if command is None:
        txt = run / "command.txt"
        command = txt.read_text().strip() if txt.is_file() else ""
    env_id = ENV_IDS[cell.env]
    finals = final_returns(run)
    algorithm = spec["algorithm"]
    metrics = [
        {
            "type": "mean_reward",
            "value": f"{f['mean']:.2f} +/- {f['std']:.2f}",
            "name": f"mean_reward on {f['label']} ({f['episodes']} episodes)",
            "verified": False,
        }
        for f in finals
    ]
    key = {k: v for k, v in cell.key.items() if v is not None}
    return {
        "library_name": "stable-baselines3",
        "tags": [
            env_id,
            "deep-reinforcement-learning",
            "reinforcement-learning",
            "stable-baselines3",
        ],
        "model-index": [
            {
                "name": algorithm,
                "results": [
                    {
                        "task": {
                            "type": "reinforcement-learning",
                            "name": "reinforcement-learning",
                        },
                        "dataset": {"name": env_id, "type": env_id},
                        "metrics": metrics,
                    }
                ],
            }
        ],
        "env_id": env_id,
        "env_kwargs": env_kwargs(cell),
        "cell": key,
        "algorithm": algorithm,
        "training_steps": int(status.get("steps", cell.budget.total_steps)),
        "seed": cell.seed,
        "host_class": host_class(status),
        "command": command,
        "policy": {
            "files": [POLICY_JSON, spec["weights"]["file"]],
            "sb3_class": spec["sb3_class"],
            "bytes": spec["weights"]["bytes"],
            "sha256": spec["weights"]["sha256"],
        },
        "final_evaluations": finals,
    }


def card_text(run: Path, cell: Any, spec: Mapping[str, Any], command: str | None = None) -> str:
    """The whole model card ``README.md`` of a run's policy."""
    import yaml  # noqa: PLC0415

    meta = card_metadata(run, cell, spec, command)
    front = yaml.safe_dump(meta, sort_keys=False, allow_unicode=True, width=100)
    kwargs = ", ".join(f"{k}={v!r}" for k, v in meta["env_kwargs"].items())
    lines = [
        "---",
        front.rstrip(),
        "---",
        "",
        f"# {meta['algorithm']} on `{meta['env_id']}`: `{run.parent.name}`, seed {cell.seed}",
        "",
        f"The deterministic policy of this run after {meta['training_steps']} training steps,",
        f"trained on host class {meta['host_class']} by",
        "",
        f"    {meta['command']}",
        "",
        "## Final evaluations (return per episode, deterministic actions)",
        "",
        *TABLE_HEAD,
    ]
    lines += [table_row(f["label"], f) for f in meta["final_evaluations"]]
    lines += [
        "",
        "The std is over episodes (ddof 0); episode seeds start at each table's first seed",
        "(`first_seed` above), the same for every policy and baseline.",
        "",
        "## Use it",
        "",
        "```python",
        "import gymnasium, sweep, sweep.policies",
        "",
        'policy = sweep.policies.load("<this run folder>")  # SB3 predict + its cell',
        "env = policy.make_env()                              # the env it was trained on",
        f'# or: env = gymnasium.make("{meta["env_id"]}", {kwargs})',
        "obs, _ = env.reset(seed=0)",
        "action, _ = policy.predict(obs, deterministic=True)",
        "```",
        "",
        "With SB3 alone: build the class named in `policy.json` (`sb3_class`) with its",
        "spaces and `kwargs`, then `load_state_dict(safetensors.torch.load_file(",
        '"policy.safetensors"))` (the project\'s README, "Use a trained agent").',
        "",
        "    python -m sweep.evaluate policy=<this run folder> disturbance=impulsive episodes=100",
        "    python -m sweep.evaluate policy=<this run folder> render=true",
        "",
    ]
    return "\n".join(lines)


def publish_files(run: str | Path, command: str | None = None) -> dict[str, bytes]:
    """``{path relative to the run folder: bytes}`` of a finished trained run's published
    policy (``policy/policy.safetensors``, ``policy.json``, ``README.md``); ``{}`` for a
    run without ``model.zip`` (a baseline)."""
    from sweep.ledger.final import run_cell_of  # noqa: PLC0415

    run = Path(run)
    if not (run / "model.zip").is_file():
        return {}
    cell = run_cell_of(run)
    algorithm = str(cell.agent.get("algorithm", "TD3"))
    files = export(run / "model.zip", algorithm)
    spec = json.loads(files[POLICY_JSON])
    card = card_text(run, cell, spec, command)
    return {
        f"{POLICY_DIR}/{POLICY_JSON}": files[POLICY_JSON],
        f"{POLICY_DIR}/{WEIGHTS}": files[WEIGHTS],
        f"{POLICY_DIR}/{CARD}": card.encode(),
    }


def read_card(path: str | Path) -> dict[str, Any]:
    """The front matter of a model card ``README.md``."""
    import yaml  # noqa: PLC0415

    text = Path(path).read_text()
    if not text.startswith("---\n"):
        raise ConfigError(f"{path}: no YAML front matter")
    return yaml.safe_load(text[4 : text.index("\n---\n", 4)])


def main(argv: list[str] | None = None) -> int:
    """``python -m sweep.policies RUN OUT [--command TEXT]``: write the published policy of
    run folder RUN (:func:`publish_files`) into folder OUT; exit 2 with one line if RUN has
    no readable ``model.zip``. ``analysis publish`` calls it (analysis imports no sweep)."""
    import argparse  # noqa: PLC0415
    import sys  # noqa: PLC0415

    parser = argparse.ArgumentParser(prog="python -m sweep.policies", description=main.__doc__)
    parser.add_argument("run", type=Path)
    parser.add_argument("out", type=Path)
    parser.add_argument("--command", default=None, help="the training command the card names")
    args = parser.parse_args(argv)
    try:
        if not (args.run / "model.zip").is_file():
            raise ConfigError(f"{args.run} has no model.zip")
        files = publish_files(args.run, args.command)
    except Exception as exc:  # one line: publish reports it beside the run
        print(f"error: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}",
              file=sys.stderr)  # fmt: skip
        return 2
    for rel, data in files.items():
        (args.out / rel).parent.mkdir(parents=True, exist_ok=True)
        (args.out / rel).write_bytes(data)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
