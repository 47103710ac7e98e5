"""SB3 callbacks: checkpoint + evaluation, the training-episode log, and progress.

They extend SB3's own ``learn`` loop (never a copy of it). Every checkpoint saves the
model and the replay buffer, marks the checkpoint complete, then appends the evaluation
rows, so a run killed at any instant resumes from a complete checkpoint.
"""

from __future__ import annotations

import logging
import os
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from sweep.training.rundir import EVAL_COLUMNS, TRAIN_COLUMNS, RunDir, append_rows

log = logging.getLogger("sweep.train")


class Clock:
    """Wall time of a run across launches: ``offset`` is what earlier launches used."""

    def __init__(self, offset: float = 0.0) -> None:
        self.offset = offset
        self.t0 = time.perf_counter()

    def __call__(self) -> float:
        return self.offset + time.perf_counter() - self.t0


class CheckpointEvalCallback(BaseCallback):
    """Every ``every`` steps: save model + replay buffer, then evaluate and append rows.

    Training stops at exactly ``total`` steps (episodic ``train_freq`` would otherwise run
    on to the end of the current episode).

    ``evaluate(model, step) -> list[dict]`` returns the evaluation rows of one checkpoint
    (all evaluation disturbances); ``on_checkpoint(step, rows)`` runs after they are saved.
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
    ) -> None:
        super().__init__()
        self.run, self.every, self.total = run, every, total
        self.evaluate_fn, self.clock = evaluate, clock
        self.keep_every = keep_every
        self.on_checkpoint = on_checkpoint
        self.last_step: int | None = None

    def _on_step(self) -> bool:
        if self.num_timesteps % self.every == 0 or self.num_timesteps == self.total:
            self.checkpoint(self.num_timesteps)
        return self.num_timesteps < self.total

    def checkpoint(self, step: int) -> list[dict]:
        run, model = self.run, self.model
        run.checkpoints.mkdir(parents=True, exist_ok=True)
        model.save(run.checkpoint_path(step))
        tmp = run.checkpoints / ".replay_buffer.tmp.pkl"
        model.save_replay_buffer(tmp)
        os.replace(tmp, run.replay_buffer(step))
        previous = run.latest_checkpoint()
        # The marker commits the checkpoint; only then is the previous one dropped, so a
        # kill at any instant leaves a model and the buffer saved with it.
        run.mark_checkpoint(step, self.clock())
        if previous is not None and previous != step:
            run.replay_buffer(previous).unlink(missing_ok=True)
            if not self._keep(previous):
                run.checkpoint_path(previous).unlink(missing_ok=True)
        rows = self.evaluate_fn(model, step)
        append_rows(run.evaluations, EVAL_COLUMNS, rows)
        self.last_step = step
        if self.on_checkpoint is not None:
            self.on_checkpoint(step, rows)
        return rows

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
