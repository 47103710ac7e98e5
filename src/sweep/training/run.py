"""Run one cell × seed: train TD3 (or evaluate a baseline) into its run folder, resumably.

A relaunch of the same command skips a finished run and resumes an interrupted one from
its latest complete checkpoint, replay buffer included; evaluation and training-episode
rows written after that checkpoint are dropped first, so no row is lost or duplicated.
"""

from __future__ import annotations

import logging
import os
import time
from pathlib import Path
from typing import Any

from omegaconf import OmegaConf

from sweep.config import SweepConfig, cell, env_spec, validate
from sweep.controllers import PolicyController
from sweep.envs import make_env
from sweep.rollouts import evaluate
from sweep.training.agents import baseline_controller
from sweep.training.callbacks import (
    CheckpointEvalCallback,
    Clock,
    ProgressCallback,
    TrainEpisodeLog,
)
from sweep.training.final import final_evaluate, final_label
from sweep.training.rundir import (
    EVAL_COLUMNS,
    TRAIN_COLUMNS,
    RunDir,
    append_rows,
    atomic_write_text,
    read_csv,
    truncate_rows,
)
from sweep.training.tensorboard import open_log

log = logging.getLogger("sweep.train")


def eval_seeds(cfg: SweepConfig) -> list[int]:
    """Checkpoint-evaluation episode seeds: the same at every checkpoint and in every cell."""
    return [cfg.eval_seed_base + i for i in range(cfg.scale.eval_episodes)]


def checkpoint_rows(cfg: SweepConfig, controller, step: int, clock: Clock) -> list[dict]:
    """Deterministic episodes on each evaluation disturbance, lift termination as in training."""
    rows = []
    for dist in cfg.disturbance.eval:
        recs, _ = evaluate(controller, env_spec(cfg, dist), eval_seeds(cfg), terminate_on_lift=True)
        wall = round(clock(), 3)
        for r in recs:
            row = {k: v for k, v in r.items() if k != "seed"}
            rows.append(
                {
                    **row,
                    "step": step,
                    "eval_disturbance": dist,
                    "episode_seed": r["seed"],
                    "wall_time": wall,
                }
            )
    return rows


def write_config(run: RunDir, cfg: SweepConfig, command: str) -> None:
    node = OmegaConf.create({"cell": cell(cfg), **cfg.to_dict()})
    text = OmegaConf.to_yaml(node)
    atomic_write_text(run.config, text)
    if not run.command.exists():
        atomic_write_text(run.command, command + "\n")


def finals_done(run: RunDir, cfg: SweepConfig) -> bool:
    return all(
        (run.final / final_label(fe.disturbance, fe.terminate_on_lift) / "episodes.csv").exists()
        for fe in cfg.final_evals
    )


def run_cell(cfg: SweepConfig, out_dir: str | os.PathLike, command: str = "") -> dict[str, Any]:
    """Train or evaluate one cell into ``out_dir``; returns the final status."""
    validate(cfg)
    run = RunDir(out_dir)
    status = run.status()
    label = f"{Path(out_dir).parent.name}/{Path(out_dir).name}"
    if status.get("state") == "done" and finals_done(run, cfg):
        log.info("skip %s: done (%s steps)", out_dir, status.get("steps"))
        return status
    run.path.mkdir(parents=True, exist_ok=True)
    write_config(run, cfg, command)
    import torch

    torch.set_num_threads(max(1, cfg.torch_threads))
    if status.get("state") != "done":
        if cfg.agent.trained:
            status = _train(cfg, run, status, label)
        else:
            status = _baseline(cfg, run)
    if cfg.final_evals:
        for fe in cfg.final_evals:
            final_evaluate(
                run.path,
                fe.disturbance,
                fe.episodes,
                series=fe.series,
                terminate_on_lift=fe.terminate_on_lift,
                vorticity=fe.vorticity,
                seed_base=cfg.final_seed_base,
                skip_existing=True,
            )
    return status


def _baseline(cfg: SweepConfig, run: RunDir) -> dict[str, Any]:
    clock = Clock()
    run.write_status(
        state="running",
        steps=0,
        total_steps=0,
        wall_time=0.0,
        pid=os.getpid(),
        launched_unix=time.time(),
    )
    truncate_rows(run.evaluations, EVAL_COLUMNS, lambda r: False)
    rows = checkpoint_rows(cfg, baseline_controller(cfg), 0, clock)
    append_rows(run.evaluations, EVAL_COLUMNS, rows)
    tb = open_log(cfg.logger, run.path)  # logger=tensorboard: the evaluation at step 0
    tb.log_evaluations(0, rows)
    tb.close()
    return run.write_status(
        state="done", steps=0, wall_time=round(clock(), 3), finished_unix=time.time()
    )


def _train(cfg: SweepConfig, run: RunDir, status: dict, label: str) -> dict[str, Any]:
    from stable_baselines3 import TD3

    total = cfg.total_steps
    env = make_env(**env_spec(cfg, terminate_on_lift=True))
    latest = run.latest_checkpoint()
    clock = Clock(float(status.get("wall_time", 0.0)) if latest is not None else 0.0)
    if latest is None:
        # A fresh start (or a crash before the first checkpoint): nothing to keep.
        for f in (run.evaluations, run.train_episodes):
            f.unlink(missing_ok=True)
        model = cfg.agent.build(env=env, seed=cfg.seed)
        start = 0
    else:
        log.info("resume %s from step %d", label, latest)
        truncate_rows(run.evaluations, EVAL_COLUMNS, lambda r: int(r["step"]) <= latest)
        truncate_rows(run.train_episodes, TRAIN_COLUMNS, lambda r: int(r["step"]) <= latest)
        model = TD3.load(run.checkpoint_path(latest), env=env, device="cpu")
        model.load_replay_buffer(run.replay_buffer(latest))
        model.set_random_seed(cfg.seed + latest)  # a fresh, reproducible stream after resume
        start = latest
    # logger=none: SB3 logs nothing (our logs are the run folder's CSV files);
    # logger=tensorboard: SB3's scalars and ours in event files (sweep.training.tensorboard)
    tb = open_log(cfg.logger, run.path)
    model.set_logger(tb.sb3_logger())
    run.write_status(
        state="running",
        steps=start,
        total_steps=total,
        wall_time=clock(),
        error=None,
        launches=int(status.get("launches", 0)) + 1,
        pid=os.getpid(),
        launched_unix=time.time(),
    )

    def evaluate_model(m, step: int) -> list[dict]:
        return checkpoint_rows(cfg, PolicyController(m), step, clock)

    episodes = read_csv(run.train_episodes)
    progress = ProgressCallback(total, start, label, cfg.progress)
    train_log = TrainEpisodeLog(run, clock, episode0=len(episodes))

    def on_checkpoint(step: int, rows: list[dict]) -> None:
        train_log.flush()
        progress.set_eval(step, rows)
        tb.log_evaluations(step, rows)
        run.write_status(state="running", steps=step, wall_time=round(clock(), 3))

    ckpt = CheckpointEvalCallback(
        run,
        cfg.scale.eval_every,
        total,
        evaluate_model,
        clock,
        keep_every=cfg.keep_every,
        on_checkpoint=on_checkpoint,
    )
    if latest is not None and not any(int(r["step"]) == latest for r in read_csv(run.evaluations)):
        ckpt.init_callback(model)  # killed between checkpoint and its evaluation rows
        on_checkpoint(latest, _append(run, evaluate_model(model, latest)))
    t_start = time.perf_counter()
    try:
        if total > start:
            model.learn(
                total - start,
                callback=[train_log, ckpt, progress, *tb.callbacks()],
                reset_num_timesteps=latest is None,
                progress_bar=False,
            )
    except BaseException as exc:
        train_log.flush()
        tb.close()
        state = "interrupted" if isinstance(exc, KeyboardInterrupt) else "failed"
        run.write_status(
            state=state, wall_time=round(clock(), 3), error=f"{type(exc).__name__}: {exc}"
        )
        raise
    train_log.flush()
    tb.close()
    model.save(run.model)
    rate = (model.num_timesteps - start) / max(time.perf_counter() - t_start, 1e-9)
    log.info("%s done: %d steps (%.0f steps/s this launch)", label, model.num_timesteps, rate)
    return run.write_status(
        state="done",
        steps=int(model.num_timesteps),
        wall_time=round(clock(), 3),
        steps_per_s=round(rate, 1),
        finished_unix=time.time(),
    )


def _append(run: RunDir, rows: list[dict]) -> list[dict]:
    append_rows(run.evaluations, EVAL_COLUMNS, rows)
    return rows
