"""SB3 callbacks: thin adapters of SB3's ``learn`` onto the run session, and progress.

They extend SB3's own loop (never a copy of it). Evaluations run at fixed steps; resume
checkpoints follow at the next rollout boundary (:mod:`sweep.ledger.session`), so a run
killed at any instant resumes exactly.
"""

from __future__ import annotations

import logging
import sys
import time

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from sweep.controllers import PolicyController
from sweep.engines.sb3.state import checkpoint_files
from sweep.ledger import faults, signals
from sweep.ledger.session import RunSession

log = logging.getLogger("sweep.train")


class CheckpointEvalCallback(BaseCallback):
    """The run session's checkpoints, driven by SB3's ``learn``.

    At step N (a multiple of ``every``, or ``total``) the policy is handed to the session
    (:meth:`~sweep.ledger.session.RunSession.evaluate`: ``model_<N>.zip`` and its rows).
    At the next rollout start c ≥ N (nothing in flight but a fresh episode) the whole model
    state is committed (:meth:`~sweep.ledger.session.RunSession.commit`). Training stops at
    exactly ``total`` steps (episodic ``train_freq`` would otherwise run on to the
    episode's end).

    A deferred pre-timeout signal (:mod:`sweep.ledger.signals`) forces a checkpoint at
    the next boundary, then the session records the requeue and the signal's handler runs.
    """

    def __init__(self, session: RunSession, every: int, total: int) -> None:
        super().__init__()
        self.session, self.every, self.total = session, every, total
        self.pending = False

    def _on_training_start(self) -> None:
        signals.requeue.deferring = True

    def _on_step(self) -> bool:
        step = self.num_timesteps
        faults.hit("step", step)
        if step % self.every == 0 or step == self.total:
            buf = faults.SaveBuffer()
            self.model.save(buf)
            self.session.evaluate(step, buf.getvalue(), PolicyController(self.model))
            self.pending = True
        if signals.requeue.pending is not None:
            self.pending = True
        return step < self.total

    def _on_rollout_start(self) -> None:
        if self.pending:
            step = self.num_timesteps
            self.session.commit(step, checkpoint_files(self.model, self.session.names(step)))
            self.pending = False
        if signals.requeue.pending is not None:
            self.session.requeued()
            signals.requeue.fire()


class TrainEpisodeLog(BaseCallback):
    """One training-episode row per finished episode (SB3's Monitor info) to the session."""

    def __init__(self, session: RunSession) -> None:
        super().__init__()
        self.session = session

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", ()):
            ep = info.get("episode")
            if ep is not None:
                self.session.episode(self.num_timesteps, float(ep["r"]), int(ep["l"]))
        return True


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
