"""SB3 callbacks: checkpoint + evaluation, the training-episode log, and progress.

They extend SB3's own ``learn`` loop (never a copy of it). Evaluations run at fixed steps;
resume checkpoints follow at the next rollout boundary, after every row they make final
is on disk (:mod:`sweep.training.checkpoint`), so a run killed at any instant resumes
exactly.
"""

from __future__ import annotations

import io
import logging
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from sweep.training import checkpoint, faults, signals
from sweep.training.rundir import (
    EVAL_COLUMNS,
    TRAIN_COLUMNS,
    RunDir,
    append_rows,
    atomic_write_bytes,
    now_iso,
)

log = logging.getLogger("sweep.train")


class Clock:
    """Wall time of a run across launches: ``offset`` is what earlier launches used."""

    def __init__(self, offset: float = 0.0) -> None:
        self.offset = offset
        self.t0 = time.perf_counter()

    def __call__(self) -> float:
        return self.offset + time.perf_counter() - self.t0


class CheckpointEvalCallback(BaseCallback):
    """Evaluations every ``every`` steps; a resume checkpoint at the next rollout boundary.

    At step N (a multiple of ``every``, or ``total``): save the evaluated policy
    (``model_<N>.zip``), evaluate it (``evaluate(model, step) -> rows``) and append the rows.
    At the next rollout start c ≥ N (nothing in flight but a fresh episode): flush the
    training-episode rows, then commit the resume checkpoint at c
    (:func:`sweep.training.checkpoint.commit`). Rows a resumed run would not redo are thus
    always on disk before the checkpoint that makes them final. Training stops at exactly
    ``total`` steps (episodic ``train_freq`` would otherwise run on to the episode's end).

    A deferred pre-timeout signal (:mod:`sweep.training.signals`) forces a checkpoint at
    the next boundary, then ``on_requeue()`` and the signal's own handler run.
    """

    def __init__(
        self,
        run: RunDir,
        every: int,
        total: int,
        evaluate: Callable[[Any, int], list[dict]],
        clock: Clock,
        keep_every: int = 0,
        on_checkpoint: Callable[[int, list[dict]], None] | None = None,
        train_log: TrainEpisodeLog | None = None,
        lock: Any = None,
        on_commit: Callable[[int], None] | None = None,
        previous: int | None = None,
    ) -> None:
        super().__init__()
        self.run, self.every, self.total = run, every, total
        self.evaluate_fn, self.clock = evaluate, clock
        self.keep_every = keep_every
        self.on_checkpoint, self.on_commit = on_checkpoint, on_commit
        self.train_log, self.lock = train_log, lock
        self.last_step: int | None = None
        self.pending = False
        self.previous = previous

    def _on_training_start(self) -> None:
        signals.requeue.deferring = True

    def _on_training_end(self) -> None:
        signals.requeue.deferring = False

    def _on_step(self) -> bool:
        step = self.num_timesteps
        faults.hit("step", step)
        if step % self.every == 0 or step == self.total:
            self.checkpoint(step)
        if signals.requeue.pending is not None:
            self.pending = True
        return step < self.total

    def _on_rollout_start(self) -> None:
        if self.pending:
            self.commit(self.num_timesteps)
        if signals.requeue.pending is not None:
            self.run.write_status(state="interrupted", requeued=True, stopped=now_iso())
            signals.requeue.fire()

    def checkpoint(self, step: int) -> list[dict]:
        """Save and evaluate the policy at ``step``; the resume checkpoint follows."""
        run, model = self.run, self.model
        buf = io.BytesIO()
        model.save(buf)
        atomic_write_bytes(run.checkpoint_path(step), buf.getvalue())
        rows = self.evaluate_fn(model, step)
        append_rows(run.evaluations, EVAL_COLUMNS, rows)
        for old in run.saved_checkpoints():
            if old != step and not self._keep(old):
                run.checkpoint_path(old).unlink(missing_ok=True)
        self.last_step = step
        self.pending = True
        if self.on_checkpoint is not None:
            self.on_checkpoint(step, rows)
        return rows

    def commit(self, step: int) -> None:
        """Commit the resume checkpoint at this rollout boundary."""
        if self.train_log is not None:
            self.train_log.flush()
        if self.lock is not None and not self.lock.owned():
            raise RuntimeError(f"{self.run.path}: lost its lock to another launch; stopping")
        info = {
            "wall_time": round(self.clock(), 3),
            "episodes": 0 if self.train_log is None else self.train_log.episode,
            "eval_step": self.last_step,
        }
        checkpoint.commit(self.run, step, self.model, info)
        keep = {step} if self.previous is None else {step, self.previous}
        checkpoint.prune(self.run, keep)
        self.previous, self.pending = step, False
        if self.on_commit is not None:
            self.on_commit(step)

    def _keep(self, step: int) -> bool:
        return self.keep_every <= 0 or step % self.keep_every == 0


class TrainEpisodeLog(BaseCallback):
    """Collect one row per finished training episode (SB3's Monitor info); ``flush`` appends."""

    def __init__(self, run: RunDir, clock: Clock, episode0: int = 0) -> None:
        super().__init__()
        self.run, self.clock = run, clock
        self.rows: list[dict] = []
        self.episode = episode0
        self.last_return: float | None = None

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", ()):
            ep = info.get("episode")
            if ep is not None:
                self.episode += 1
                self.last_return = float(ep["r"])
                self.rows.append(
                    {
                        "step": self.num_timesteps,
                        "episode": self.episode,
                        "return": float(ep["r"]),
                        "length": int(ep["l"]),
                        "wall_time": round(self.clock(), 3),
                    }
                )
        return True

    def flush(self) -> None:
        if self.rows:
            append_rows(self.run.train_episodes, TRAIN_COLUMNS, self.rows)
            self.rows = []


class ProgressCallback(BaseCallback):
    """A tqdm bar (steps, steps/s, ETA, last evaluation return) on a terminal; plain log
    lines every ``interval`` seconds otherwise (``mode``: auto | bar | log | off)."""

    def __init__(
        self, total: int, start: int, label: str, mode: str = "auto", interval: float = 60.0
    ) -> None:
        super().__init__()
        self.total, self.start, self.label, self.interval = total, start, label, interval
        if mode == "auto":
            mode = "bar" if sys.stderr.isatty() else "log"
        self.mode = mode
        self.bar = None
        self.last_eval: float | None = None
        self._t_last = time.perf_counter()
        self._t0 = self._t_last

    def _on_training_start(self) -> None:
        if self.mode == "bar":
            from tqdm.auto import tqdm

            self.bar = tqdm(
                total=self.total,
                initial=self.start,
                unit="step",
                desc=self.label,
                dynamic_ncols=True,
                smoothing=0.05,
            )

    def set_eval(self, step: int, rows: list[dict]) -> None:
        self.last_eval = float(np.mean([r["return"] for r in rows])) if rows else None
        if self.bar is not None:
            self.bar.set_postfix(eval_return=f"{self.last_eval:.1f}", refresh=False)
        elif self.mode == "log":
            log.info("%s step %d: mean evaluation return %.2f", self.label, step, self.last_eval)

    def _on_step(self) -> bool:
        if self.bar is not None:
            self.bar.update(1)
        elif self.mode == "log":
            now = time.perf_counter()
            if now - self._t_last >= self.interval:
                done = self.num_timesteps - self.start
                rate = done / max(now - self._t0, 1e-9)
                eta = (self.total - self.num_timesteps) / max(rate, 1e-9)
                log.info(
                    "%s %d/%d steps, %.0f steps/s, ETA %.0f s, last eval return %s",
                    self.label,
                    self.num_timesteps,
                    self.total,
                    rate,
                    eta,
                    "-" if self.last_eval is None else f"{self.last_eval:.2f}",
                )
                self._t_last = now
        return True

    def _on_training_end(self) -> None:
        if self.bar is not None:
            self.bar.close()
