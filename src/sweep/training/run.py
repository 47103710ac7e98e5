"""Run one cell × seed: train TD3 (or evaluate a baseline) into its run folder, as a ledger.

One launch at a time holds the folder (:mod:`sweep.training.lock`); a relaunch must ask
for the same run (:mod:`sweep.training.identity`). It skips a finished run and resumes an
interrupted one from its latest complete resume checkpoint (:mod:`sweep.training.checkpoint`)
after cutting the CSV files back to that checkpoint, so the resumed run's rows and model
are bit for bit those of an uninterrupted run (wall times aside). SIGTERM/SIGINT stop it
with status ``interrupted`` (:mod:`sweep.training.signals`).
"""

from __future__ import annotations

import io
import logging
import os
import shutil
import time
from pathlib import Path
from typing import Any

from omegaconf import OmegaConf

from sweep.config import SweepConfig, cell, env_spec, validate
from sweep.controllers import PolicyController
from sweep.envs import make_env
from sweep.rollouts import evaluate
from sweep.training import faults, identity
from sweep.training.agents import baseline_controller
from sweep.training.callbacks import (
    CheckpointEvalCallback,
    Clock,
    ProgressCallback,
    TrainEpisodeLog,
)
from sweep.training.checkpoint import (
    EpisodeStart,
    cut_csvs,
    latest_resume,
    load_buffer,
    prune,
    restore_state,
)
from sweep.training.final import final_evaluate, final_label
from sweep.training.lock import RunLock
from sweep.training.rundir import (
    EVAL_COLUMNS,
    RunDir,
    append_rows,
    atomic_write_bytes,
    atomic_write_text,
    now_iso,
    truncate_rows,
)
from sweep.training.signals import Interrupted, stop_on_signals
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
        faults.hit("eval")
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


def check_identity(run: RunDir, cfg: SweepConfig, status: dict) -> str:
    """``same`` or ``extend`` (a larger ``total_steps``); raises ConfigError otherwise."""
    if not run.config.exists():
        return "same"
    stored = identity.as_dict(OmegaConf.to_container(OmegaConf.load(run.config)))
    return identity.check(
        str(run.path),
        stored,
        identity.as_dict(cfg),
        done=status.get("state") == "done",
        can_continue=run.latest_checkpoint() is not None,
    )


def run_cell(cfg: SweepConfig, out_dir: str | os.PathLike, command: str = "") -> dict[str, Any]:
    """Train or evaluate one cell into ``out_dir`` under its lock; returns the final status.

    Raises ConfigError (bad config, or a folder holding another run), LockHeld (another
    launch holds the folder) and signals.Interrupted (SIGTERM/SIGINT: status ``interrupted``).
    """
    validate(cfg)
    run = RunDir(out_dir)
    with RunLock(run.path, wait_s=cfg.lock_wait) as lock, stop_on_signals():
        run.clean_temporaries()
        status = run.status()
        mode = check_identity(run, cfg, status)
        label = f"{Path(out_dir).parent.name}/{Path(out_dir).name}"
        if mode == "same" and status.get("state") == "done" and finals_done(run, cfg):
            finish_storage(run, cfg)
            log.info("skip %s: done (%s steps)", out_dir, status.get("steps"))
            return status
        if mode == "extend":
            log.info("%s: continue to total_steps=%d", label, cfg.total_steps)
            run.model.unlink(missing_ok=True)  # the old budget's model and final evaluations
            shutil.rmtree(run.final, ignore_errors=True)
            status = run.write_status(state="running", total_steps=cfg.total_steps)
        write_config(run, cfg, command)
        import torch

        torch.set_num_threads(max(1, cfg.torch_threads))
        if status.get("state") != "done":
            if cfg.agent.trained:
                status = _train(cfg, run, status, label, lock)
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


def _stopped(run: RunDir, clock: Clock, exc: BaseException) -> None:
    """Record why a run stopped: ``interrupted`` for signals, ``failed`` otherwise."""
    stop = isinstance(exc, Interrupted | KeyboardInterrupt | SystemExit)
    run.write_status(
        state="interrupted" if stop else "failed",
        wall_time=round(clock(), 3),
        error=f"{type(exc).__name__}: {exc}",
        stopped=now_iso(),
    )


def _baseline(cfg: SweepConfig, run: RunDir) -> dict[str, Any]:
    clock = Clock()
    run.write_status(
        state="running",
        steps=0,
        total_steps=0,
        wall_time=0.0,
        error=None,
        pid=os.getpid(),
        launched_unix=time.time(),
    )
    try:
        truncate_rows(run.evaluations, EVAL_COLUMNS, lambda r: False)
        rows = checkpoint_rows(cfg, baseline_controller(cfg), 0, clock)
        append_rows(run.evaluations, EVAL_COLUMNS, rows)
    except BaseException as exc:
        _stopped(run, clock, exc)
        raise
    tb = open_log(cfg.logger, run.path)  # logger=tensorboard: the evaluation at step 0
    tb.log_evaluations(0, rows)
    tb.close()
    return run.write_status(
        state="done", steps=0, wall_time=round(clock(), 3), finished_unix=time.time()
    )


def finish_storage(run: RunDir, cfg: SweepConfig) -> None:
    """After ``done``: drop the resume checkpoints (all, or all but the latest with
    ``keep_replay_buffer``) and the last evaluated policy when it is ``model.zip``."""
    if not run.checkpoints.exists():
        return
    latest = run.latest_checkpoint()
    keep = {latest} if cfg.keep_replay_buffer and latest is not None else set()
    prune(run, keep)
    if not keep:
        run.latest_marker.unlink(missing_ok=True)
    steps = int(run.status().get("steps", -1))
    if run.model.exists() and cfg.keep_every > 0 and steps % cfg.keep_every != 0:
        run.checkpoint_path(steps).unlink(missing_ok=True)


def _train(cfg: SweepConfig, run: RunDir, status: dict, label: str, lock) -> dict[str, Any]:
    from stable_baselines3 import TD3

    total = cfg.total_steps
    run.model.unlink(missing_ok=True)  # a final model without status done is not final
    env = EpisodeStart(make_env(**env_spec(cfg, terminate_on_lift=True)))
    resume = latest_resume(run, at_most=total)
    if resume is None:
        # A fresh start (or a crash before the first checkpoint): nothing to keep.
        for f in (run.evaluations, run.train_episodes):
            f.unlink(missing_ok=True)
        prune(run, set())
        model = cfg.agent.build(env=env, seed=cfg.seed)
        start, episodes, clock = 0, 0, Clock(0.0)
    else:
        log.info("resume %s from step %d", label, resume.step)
        cut_csvs(run, resume.manifest)
        model = TD3.load(io.BytesIO(resume.model), env=env, device="cpu")
        load_buffer(model.replay_buffer, resume.buffer)
        restore_state(model, resume.state)  # last: loading reseeds every generator
        prune(run, {resume.step})
        start, episodes = resume.step, int(resume.manifest["episodes"])
        clock = Clock(float(resume.manifest["wall_time"]))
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
        requeued=None,
        launches=int(status.get("launches", 0)) + 1,
        pid=os.getpid(),
        launched_unix=time.time(),
    )

    def evaluate_model(m, step: int) -> list[dict]:
        return checkpoint_rows(cfg, PolicyController(m), step, clock)

    progress = ProgressCallback(total, start, label, cfg.progress)
    train_log = TrainEpisodeLog(run, clock, episode0=episodes)

    def on_checkpoint(step: int, rows: list[dict]) -> None:
        progress.set_eval(step, rows)
        tb.log_evaluations(step, rows)

    def on_commit(step: int) -> None:
        run.write_status(state="running", steps=step, wall_time=round(clock(), 3))

    ckpt = CheckpointEvalCallback(
        run,
        cfg.scale.eval_every,
        total,
        evaluate_model,
        clock,
        keep_every=cfg.keep_every,
        on_checkpoint=on_checkpoint,
        train_log=train_log,
        lock=lock,
        on_commit=on_commit,
        previous=None if resume is None else resume.step,
    )
    t_start = time.perf_counter()
    try:
        if total > start:
            model.learn(
                total - start,
                callback=[train_log, ckpt, progress, *tb.callbacks()],
                reset_num_timesteps=resume is None,
                progress_bar=False,
            )
        train_log.flush()
        buf = io.BytesIO()
        model.save(buf)
        atomic_write_bytes(run.model, buf.getvalue())
    except BaseException as exc:
        train_log.flush()
        tb.close()
        _stopped(run, clock, exc)
        raise
    tb.close()
    rate = (model.num_timesteps - start) / max(time.perf_counter() - t_start, 1e-9)
    log.info("%s done: %d steps (%.0f steps/s this launch)", label, model.num_timesteps, rate)
    done = run.write_status(
        state="done",
        steps=int(model.num_timesteps),
        wall_time=round(clock(), 3),
        steps_per_s=round(rate, 1),
        finished_unix=time.time(),
    )
    finish_storage(run, cfg)
    return done
