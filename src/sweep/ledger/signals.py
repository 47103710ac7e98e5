"""Signals during a run: stop cleanly on SIGTERM/SIGINT, checkpoint and requeue on SLURM's
pre-timeout signal.

- SIGTERM (what SLURM and most schedulers send before SIGKILL) and SIGINT (Ctrl-C) raise
  :class:`Interrupted` in the main thread wherever it is; the run flushes its rows, writes
  ``status.json`` as ``interrupted`` and the process exits with 128 + the signal number.
  Every committed row and checkpoint is kept; the relaunch resumes exactly. A library may
  turn the :class:`Interrupted` into another error on its way out (torch's zip writer
  does, when the signal lands inside ``model.save``): :func:`as_interrupted` finds it in
  the error's chain, so such a stop is still a stop.
- The submitit launcher asks SLURM for a warning signal ``signal_delay_s`` seconds before
  the time limit (``SIGUSR2``, or ``$SUBMITIT_PREEMPT_SIGNAL``) and installs a handler that
  requeues the job. While a TD3 run trains (either engine), that handler is deferred: the
  run takes a resume checkpoint at the next rollout boundary (within one episode; in a
  population, every training member at its own), writes ``interrupted`` with
  ``requeued: true``, and only then calls submitit's handler, which requeues the job and
  exits; the requeued job resumes from that checkpoint. A signal that comes after the last
  rollout start is passed on once training is over and ``model.zip`` is written: the
  requeued job runs the final evaluations only. One that comes during the final
  evaluations is passed on at once (what is on disk of them is kept).
"""

from __future__ import annotations

import os
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any


class Interrupted(BaseException):
    """Raised in the main thread by SIGTERM or SIGINT."""

    def __init__(self, signum: int) -> None:
        super().__init__(f"stopped by {signal.Signals(signum).name}")
        self.signum = signum


def as_interrupted(exc: BaseException) -> Interrupted | None:
    """The :class:`Interrupted` behind ``exc``: ``exc`` itself, or one in its chain of
    causes and contexts (an error raised while the signal's exception unwound), else None.

    A SIGTERM during ``torch.save`` surfaces as ``RuntimeError: [enforce fail at
    inline_container.cc] unexpected pos``, whose context is the :class:`Interrupted`."""
    todo, seen = [exc], set()
    while todo:
        e = todo.pop()
        if isinstance(e, Interrupted):
            return e
        if id(e) in seen:
            continue
        seen.add(id(e))
        todo += [c for c in (e.__context__, e.__cause__) if c is not None]
    return None


def preempt_signal() -> int:
    return int(getattr(signal, "SIG" + os.environ.get("SUBMITIT_PREEMPT_SIGNAL", "USR2")))


class Requeue:
    """A deferred pre-timeout signal: ``pending`` until :meth:`fire` passes it on."""

    def __init__(self) -> None:
        self.pending: tuple[int, Any, Any] | None = None  # (signum, frame, handler)
        self.deferring = False  # true while a TD3 run can take a checkpoint first

    def fire(self) -> None:
        """Pass the signal on to submitit's handler, which requeues the job and exits.

        The requeue ends the job's step: SLURM sends it SIGTERM at once, while the run is
        still writing its last rows and ``status.json``. As submitit's own handler does,
        that SIGTERM is ignored from here on, so it cannot cut the cleanup."""
        signum, frame, handler = self.pending  # type: ignore[misc]
        self.pending = None
        _ignore(signal.SIGTERM)
        handler(signum, frame)

    def release(self, *sessions: Any) -> None:
        """Training is over (``trained_out`` recorded): stop deferring. A signal that came
        after the last rollout start is passed on now, once ``sessions`` have recorded the
        requeue, if final evaluations remain: the requeued job runs them, where they
        could otherwise run into the time limit. With none left the job is over and the
        signal is dropped."""
        self.deferring = False
        if self.pending is None:
            return
        if not any(session.status.get("state") == "finals" for session in sessions):
            self.pending = None  # nothing left for a requeued job: this one ends now
            return
        for session in sessions:
            session.requeued()
        self.fire()


requeue = Requeue()


def _ignore(*signums: int) -> None:
    """Ignore these signals from now on (main thread only: elsewhere nothing changes)."""
    if threading.current_thread() is threading.main_thread():
        for s in signums:
            signal.signal(s, signal.SIG_IGN)


@contextmanager
def stop_on_signals() -> Iterator[Requeue]:
    """Install the handlers for the block (main thread only; a no-op elsewhere)."""
    if threading.current_thread() is not threading.main_thread():
        yield requeue
        return

    def stop(signum: int, frame: Any) -> None:
        # a second Ctrl-C, or the scheduler's SIGTERM after a Ctrl-C, must not cut the cleanup
        _ignore(signal.SIGTERM, signal.SIGINT)
        raise Interrupted(signum)

    usr = preempt_signal()
    previous = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGINT, usr)}
    submitit = previous[usr]

    def defer(signum: int, frame: Any) -> None:
        requeue.pending = (signum, frame, submitit)
        if not requeue.deferring:
            requeue.fire()

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    if callable(submitit):
        signal.signal(usr, defer)
    try:
        yield requeue
    finally:
        for s, h in previous.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)
        requeue.pending, requeue.deferring = None, False
