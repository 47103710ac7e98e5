"""Final evaluations of a run folder (a trained TD3 run or a baseline): the writer behind
``python -m sweep.evaluate`` and the ``final_evals`` of an experiment.

Runs ``episodes`` deterministic episodes at the fixed seeds seed_base + i (the same for
every policy and cell, so comparisons are paired), lift termination off unless asked,
batched for the Wagner env, and writes ``final/<label>/episodes.csv``, ``series.csv`` (the
first ``series`` episodes) and ``meta.json`` under the run folder (docs/run-folder.md).
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from sweep.config import SweepConfig, env_spec
from sweep.config_errors import ConfigError
from sweep.rollouts import evaluate
from sweep.training.agents import baseline_controller
from sweep.training.rundir import EPISODE_COLUMNS, RunDir, atomic_write_text, csv_text

log = logging.getLogger("sweep.final")


def progress_logger(label: str, every: int = 0) -> Callable[[int, int], None]:
    """A ``progress(done, total)`` that logs one line per ``every`` episodes (default:
    a tenth of the evaluation, at least one episode) with the elapsed time and an ETA."""
    t0 = time.perf_counter()

    def report(done: int, total: int) -> None:
        step = every or max(1, total // 10)
        if done % step and done != total:
            return
        elapsed = time.perf_counter() - t0
        eta = elapsed / done * (total - done)
        log.info("final %s: %d/%d episodes (%.0f s, ETA %.0f s)", label, done, total, elapsed, eta)

    return report


def final_label(disturbance: str, terminate_on_lift: bool = False) -> str:
    return disturbance + ("-terminate" if terminate_on_lift else "")


def load_run_config(run: RunDir) -> SweepConfig:
    if not run.config.exists():
        raise ConfigError(f"{run.path} is not a run folder: it has no config.yaml")
    raw = OmegaConf.load(run.config)
    assert isinstance(raw, DictConfig), f"{run.config} is not a mapping"
    raw.pop("cell", None)
    cfg = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(SweepConfig), raw))
    assert isinstance(cfg, SweepConfig)
    return cfg


def load_controller(run: RunDir, cfg: SweepConfig, checkpoint: str | int = "latest"):
    """(controller, checkpoint step or None) of a run: its baseline or its TD3 policy."""
    from sweep.controllers import PolicyController

    if not cfg.agent.trained:
        return baseline_controller(cfg), None
    from stable_baselines3 import TD3

    final = int(run.status().get("steps", cfg.total_steps))
    if checkpoint == "latest":
        if run.model.exists():
            path, step = run.model, final
        else:
            saved = run.saved_checkpoints()
            if not saved:
                raise ConfigError(f"{run.path} has no model.zip and no evaluated checkpoint yet")
            step = saved[-1]
            path = run.checkpoint_path(step)
    else:
        step = int(checkpoint)
        path = run.checkpoint_path(step)
        if not path.exists() and step == final and run.model.exists():
            path = run.model  # the last evaluated policy is the final model
        if not path.exists():
            have = ", ".join(map(str, run.saved_checkpoints())) or "none"
            raise ConfigError(f"no checkpoint at step {step} in {run.path}; saved: {have}")
    return PolicyController(TD3.load(path, device="cpu")), step


def final_evaluate(
    run_path: str | Path,
    disturbance: str,
    episodes: int,
    series: int = 3,
    terminate_on_lift: bool = False,
    vorticity: bool = False,
    seed_base: int = 2_000_000,
    checkpoint: str | int = "latest",
    skip_existing: bool = False,
) -> Path:
    """Evaluate one run folder; returns the output folder ``final/<label>``."""
    run = RunDir(run_path)
    cfg = load_run_config(run)
    out = run.final / final_label(disturbance, terminate_on_lift)
    if skip_existing and (out / "episodes.csv").exists():
        return out
    controller, step = load_controller(run, cfg, checkpoint)
    seeds = [seed_base + i for i in range(episodes)]
    spec = env_spec(cfg, disturbance)
    if vorticity and cfg.env.name == "viscous":
        spec["record_vorticity"] = True
    t0 = time.perf_counter()
    label = f"{run.path.parent.name}/{run.path.name} {out.name}"
    records, all_series = evaluate(
        controller, spec, seeds, terminate_on_lift, series, progress=progress_logger(label)
    )
    rows = [
        {
            **{k: v for k, v in r.items() if k != "seed"},
            "episode_seed": r["seed"],
            "eval_disturbance": disturbance,
        }
        for r in records
    ]
    atomic_write_text(out / "episodes.csv", csv_text(EPISODE_COLUMNS, rows, header=True))
    long_rows, cols = [], ["seed", "k"]
    for seed, s in zip(seeds, all_series, strict=False):
        keys = [k for k in s if getattr(s[k], "ndim", 0) == 1]
        cols += [k for k in keys if k not in cols]
        for k in range(len(s["t"])):
            long_rows.append({"seed": seed, "k": k, **{key: float(s[key][k]) for key in keys}})
    atomic_write_text(out / "series.csv", csv_text(cols, long_rows, header=True))
    if vorticity and all_series and "vorticity" in all_series[0]:
        import numpy as np

        snapshots: dict[str, Any] = all_series[0]["vorticity"]  # type: ignore[assignment]
        np.savez_compressed(out / "vorticity.npz", **snapshots)
    meta = {
        "eval_disturbance": disturbance,
        "episodes": episodes,
        "first_seed": seed_base,
        "terminate_on_lift": terminate_on_lift,
        "checkpoint_step": step,
        "wall_time": round(time.perf_counter() - t0, 3),
    }
    atomic_write_text(out / "meta.json", json.dumps(meta, indent=2) + "\n")
    return out
