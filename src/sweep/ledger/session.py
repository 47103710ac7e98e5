"""The run session: one run folder's lifecycle as a ledger, whatever engine trains it.

A :class:`RunSession` owns, for one :class:`~sweep.cell.compose.Cell`:

- the **lock** (:mod:`sweep.ledger.lock`): one launch at a time holds the folder; a second
  fails at once naming the holder (or waits ``lock_wait`` seconds);
- the **identity** (:mod:`sweep.ledger.identity`): a relaunch must ask for the same run; a
  larger ``total_steps`` *extends* it from its latest resume checkpoint;
- the **status** (``status.json``): ``running`` → ``finals`` (training over, final
  evaluations still being written) → ``done``; ``interrupted`` (a signal) or ``failed``;
- the **checkpoint → evaluate → commit** order: at an evaluation step the engine hands
  over the policy (:meth:`evaluate`: ``model_<N>.zip`` and the evaluation rows); at its next
  boundary where nothing is in flight, its whole state (:meth:`commit`: the files and a
  marker written last, with the hashes of the CSV files, :mod:`sweep.ledger.checkpoint`);
- **resume** (:meth:`resume`): the latest complete checkpoint, verified by hash, with a
  fallback to the previous one; the CSV files cut back to that checkpoint;
- the **final evaluations** (:mod:`sweep.ledger.final`) and **storage** (what a finished
  run keeps).

An engine is an adapter: it trains, says when a checkpoint is due and hands over its
state as bytes; it writes nothing into the folder itself.
"""

from __future__ import annotations

import logging
import os
import shutil
import time
from collections.abc import Callable, Sequence
from typing import Any

from sweep.cell.compose import Cell
from sweep.ledger import checkpoint, faults, host, identity
from sweep.ledger.final import final_evaluate, final_label
from sweep.ledger.lock import RunLock
from sweep.ledger.rundir import (
    EVAL_COLUMNS,
    TRAIN_COLUMNS,
    RunDir,
    append_rows,
    atomic_write_bytes,
    atomic_write_text,
    now_iso,
    truncate_rows,
)
from sweep.ledger.signals import as_interrupted

log = logging.getLogger("sweep.train")

#: States of ``status.json``; ``finals``: trained, final evaluations still being written.
STATES = ("running", "finals", "done", "interrupted", "failed")


class Clock:
    """Wall time of a run across launches: ``offset`` is what earlier launches used."""

    def __init__(self, offset: float = 0.0) -> None:
        self.offset = offset
        self.t0 = time.perf_counter()

    def __call__(self) -> float:
        return self.offset + time.perf_counter() - self.t0


def checkpoint_rows(cell: Cell, controller, step: int, clock: Callable[[], float]) -> list[dict]:
    """Deterministic episodes on each evaluation disturbance, lift termination as in training."""
    from sweep.evaluation.rollouts import evaluate  # noqa: PLC0415

    rows = []
    for dist in cell.eval_disturbances:
        recs, _ = evaluate(
            controller, cell.spec(dist), list(cell.budget.eval_seeds), terminate_on_lift=True
        )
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


def config_text(cell: Cell) -> str:
    from omegaconf import OmegaConf  # noqa: PLC0415

    return OmegaConf.to_yaml(OmegaConf.create({"cell": cell.key, **cell.config.to_dict()}))


def check_identity(run: RunDir, cell: Cell, status: dict) -> str:
    """``same`` or ``extend`` (a larger ``total_steps``); raises ConfigError otherwise."""
    if not run.config.exists():
        return "same"
    from omegaconf import OmegaConf  # noqa: PLC0415

    stored = identity.as_dict(OmegaConf.to_container(OmegaConf.load(run.config)))
    return identity.check(
        str(run.path),
        stored,
        identity.as_dict(cell.config),
        done=status.get("state") in ("done", "finals"),
        can_continue=run.latest_checkpoint() is not None,
    )


class RunSession:
    """The lifecycle of one run folder (module docstring). Use as a context manager: it
    holds the lock from ``__enter__`` to ``__exit__``."""

    def __init__(
        self,
        cell: Cell,
        command: str = "",
        engine: dict[str, Any] | None = None,
        on_evaluation: Sequence[Callable[[int, list[dict]], None]] = (),
    ) -> None:
        self.cell = cell
        self.run = RunDir(cell.folder)
        self.command = command
        self.engine = engine
        self.on_evaluation = list(on_evaluation)
        self.lock: RunLock | None = None
        self.status: dict[str, Any] = {}
        self.mode = "same"
        self.clock = Clock()
        self.episodes = 0  # training episodes so far (the next row's number - 1)
        self.pending: list[dict] = []  # training-episode rows not yet on disk
        self.previous: int | None = None  # the last committed checkpoint step
        self.eval_step: int | None = None  # the last evaluated step
        self.host_recorded = False  # this launch's host is in status.json

    # -- lock and identity ---------------------------------------------------------------
    def __enter__(self) -> RunSession:
        self.run.path.mkdir(parents=True, exist_ok=True)
        self.lock = RunLock(self.run.path, wait_s=self.cell.config.lock_wait)
        self.lock.__enter__()
        try:
            self.run.clean_temporaries()
            self.status = self.run.status()
            self.mode = check_identity(self.run, self.cell, self.status)
        except BaseException:
            self.lock.__exit__(None, None, None)
            raise
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.lock is not None:
            self.lock.__exit__(*exc)

    @property
    def label(self) -> str:
        return self.cell.label

    # -- what this launch has to do --------------------------------------------------------
    def finals_done(self) -> bool:
        return all(
            (
                self.run.final
                / final_label(fe.disturbance, fe.terminate_on_lift, fe.perturb)
                / "episodes.csv"
            ).exists()
            for fe in self.cell.final_evals
        )

    def trained(self) -> bool:
        """Training (or a baseline's evaluation) is over: only finals may be left."""
        state = self.status.get("state")
        if self.mode != "same":
            return False
        # a run stopped during its final evaluations keeps phase "finals"
        return state in ("done", "finals") or self.status.get("phase") == "finals"

    def complete(self) -> bool:
        """Nothing left to do (a finished run launched again): storage tidied, logged."""
        if self.trained() and self.status.get("state") == "done" and self.finals_done():
            self.finish_storage()
            log.info("skip %s: done (%s steps)", self.run.path, self.status.get("steps"))
            return True
        return False

    def prepare(self) -> None:
        """Record the config (and extend the budget if asked) before any work."""
        if self.mode == "extend":
            log.info("%s: continue to total_steps=%d", self.label, self.cell.budget.total_steps)
            self.run.model.unlink(missing_ok=True)  # the old budget's model
            self.keep_finals()
            # the old budget's phase ("finals") goes too: a stop before this launch's first
            # status write must leave a run that trains on, never one that looks trained
            self.status = self.run.write_status(
                state="running", phase="training", total_steps=self.cell.budget.total_steps
            )
        atomic_write_text(self.run.config, config_text(self.cell))
        if not self.run.command.exists():
            atomic_write_text(self.run.command, self.command + "\n")

    def keep_finals(self) -> None:
        """Before an extension: the old budget's final evaluations move to
        ``final@<steps>/`` (the policy they describe stays as ``model_<steps>.zip`` where
        ``keep_every`` divides it), so that budget's results survive the longer run; final
        evaluations of an unfinished training describe no budget and go."""
        old = self.run.final
        if not old.exists():
            return
        trained = self.status.get("phase") == "finals" or self.status.get("state") in (
            "done",
            "finals",
        )
        steps = self.status.get("steps")
        if trained and isinstance(steps, int) and steps > 0:
            kept = self.run.final_at(steps)
            shutil.rmtree(kept, ignore_errors=True)  # os.replace needs it gone
            os.replace(old, kept)
            log.info("%s: the final evaluations at %d steps kept in %s", self.label, steps, kept)
        else:
            shutil.rmtree(old, ignore_errors=True)

    def resume(self) -> checkpoint.Resume | None:
        """The latest complete resume checkpoint (CSV files cut back to it), or None for a
        fresh start (the rows of an earlier start that never committed removed)."""
        run = self.run
        run.model.unlink(missing_ok=True)  # a final model without status done is not final
        found = checkpoint.latest_resume(run, at_most=self.cell.budget.total_steps)
        if found is None:
            for f in (run.evaluations, run.train_episodes):
                f.unlink(missing_ok=True)
            checkpoint.prune(run, set())
            self.clock, self.episodes, self.previous = Clock(0.0), 0, None
            return None
        log.info("resume %s from step %d", self.label, found.step)
        checkpoint.cut_csvs(run, found.manifest)
        checkpoint.prune(run, {found.step})
        self.clock = Clock(float(found.manifest["wall_time"]))
        self.episodes = int(found.manifest["episodes"])
        self.previous = found.step
        self.eval_step = found.manifest.get("eval_step")
        return found

    def started(self, step: int) -> None:
        self.host_recorded = True
        self.status = self.run.write_status(
            state="running",
            phase="training",
            steps=step,
            total_steps=self.cell.budget.total_steps if self.cell.trained else 0,
            wall_time=round(self.clock(), 3),
            error=None,
            requeued=None,
            launches=int(self.status.get("launches", 0)) + 1,
            pid=os.getpid(),
            launched_unix=time.time(),
            **host.launch_fields(self.status),
            **({"engine": self.engine} if self.engine is not None else {}),
        )

    # -- checkpoint → evaluate → commit ------------------------------------------------------
    def episode(self, step: int, ret: float, length: int) -> None:
        """One finished training episode (on disk at the next commit)."""
        self.episodes += 1
        row = {
            "step": step,
            "episode": self.episodes,
            "return": ret,
            "length": length,
            "wall_time": round(self.clock(), 3),
        }
        self.pending.append(row)

    def flush(self) -> None:
        if self.pending:
            append_rows(self.run.train_episodes, TRAIN_COLUMNS, self.pending)
            self.pending = []

    def evaluate(self, step: int, policy: bytes, controller) -> list[dict]:
        """The policy at evaluation step ``step``: saved (``model_<step>.zip``), evaluated,
        its rows appended; older evaluated policies not kept are removed."""
        run = self.run
        atomic_write_bytes(run.checkpoint_path(step), policy)
        rows = checkpoint_rows(self.cell, controller, step, self.clock)
        append_rows(run.evaluations, EVAL_COLUMNS, rows)
        keep_every = self.cell.budget.keep_every
        for old in run.saved_checkpoints():
            if old != step and not (keep_every <= 0 or old % keep_every == 0):
                run.checkpoint_path(old).unlink(missing_ok=True)
        self.eval_step = step
        for hook in self.on_evaluation:
            hook(step, rows)
        return rows

    def commit(self, step: int, files: dict[str, bytes]) -> None:
        """The resume checkpoint at ``step`` (a boundary where nothing is in flight):
        the training rows so far, then ``files`` and the marker (written last)."""
        self.flush()
        if self.lock is not None and not self.lock.owned():
            raise RuntimeError(f"{self.run.path}: lost its lock to another launch; stopping")
        info = {
            "wall_time": round(self.clock(), 3),
            "episodes": self.episodes,
            "eval_step": self.eval_step,
        }
        checkpoint.commit_files(self.run, step, files, info)
        keep = {step} if self.previous is None else {step, self.previous}
        checkpoint.prune(self.run, keep)
        self.previous = step
        self.status = self.run.write_status(
            state="running", steps=step, wall_time=info["wall_time"]
        )

    def requeued(self) -> None:
        self.status = self.run.write_status(state="interrupted", requeued=True, stopped=now_iso())

    def names(self, step: int) -> dict[str, str]:
        """The resume checkpoint's file names at ``step``, by role."""
        run = self.run
        return {
            "model": run.resume_model(step).name,
            "buffer": run.replay_buffer(step).name,
            "state": run.resume_state(step).name,
        }

    # -- the end -----------------------------------------------------------------------------
    def trained_out(self, steps: int, model: bytes | None, rate: float | None = None) -> None:
        """Training is over at ``steps``: the last rows and ``model.zip`` on disk; status
        ``finals`` while final evaluations remain, else ``done``."""
        self.flush()
        if model is not None:
            atomic_write_bytes(self.run.model, model)
        state = "finals" if self.cell.final_evals else "done"
        extra = {"steps_per_s": round(rate, 1)} if rate is not None else {}
        self.status = self.run.write_status(
            state=state,
            phase="finals",
            steps=int(steps),
            wall_time=round(self.clock(), 3),
            finished_unix=time.time(),
            **extra,
        )
        if state == "done":
            self.finish_storage()

    def finals(self) -> None:
        """Every final evaluation not yet on disk, then status ``done`` and storage."""
        if not self.host_recorded and not self.finals_done():  # a launch for the finals only
            self.host_recorded = True
            self.status = self.run.write_status(**host.launch_fields(self.status))
        for fe in self.cell.final_evals:
            final_evaluate(self.cell, fe, skip_existing=True)
        if self.status.get("state") != "done":
            self.status = self.run.write_status(state="done", error=None, finals_unix=time.time())
        self.finish_storage()

    def stopped(self, exc: BaseException) -> None:
        """Record why a run stopped: ``interrupted`` for signals (also when a library turned
        the signal's exception into another error), ``failed`` otherwise."""
        self.flush_safely()
        signalled = as_interrupted(exc)
        stop = signalled is not None or isinstance(exc, KeyboardInterrupt | SystemExit)
        why = signalled or exc
        self.status = self.run.write_status(
            state="interrupted" if stop else "failed",
            wall_time=round(self.clock(), 3),
            error=f"{type(why).__name__}: {why}",
            stopped=now_iso(),
        )

    def flush_safely(self) -> None:
        """Rows after the last commit are redone by a resume: writing them is harmless
        and keeps an interrupted folder readable."""
        try:
            self.flush()
        except OSError as err:  # a full disk must not hide the original error
            log.warning("%s: could not write the last training rows: %s", self.run.path, err)

    def finish_storage(self) -> None:
        """After ``done``: drop the resume checkpoints (all, or all but the latest with
        ``keep_replay_buffer``) and the last evaluated policy when it is ``model.zip``."""
        run = self.run
        if not run.checkpoints.exists():
            return
        latest = run.latest_checkpoint()
        keep = {latest} if self.cell.budget.keep_replay_buffer and latest is not None else set()
        checkpoint.prune(run, keep)
        if not keep:
            run.latest_marker.unlink(missing_ok=True)
        steps = int(run.status().get("steps", -1))
        keep_every = self.cell.budget.keep_every
        if run.model.exists() and keep_every > 0 and steps % keep_every != 0:
            run.checkpoint_path(steps).unlink(missing_ok=True)

    # -- a baseline: one evaluation at step 0 ----------------------------------------------
    def baseline(self) -> list[dict]:
        self.clock = Clock()
        self.started(0)
        try:
            truncate_rows(self.run.evaluations, EVAL_COLUMNS, lambda r: False)
            rows = checkpoint_rows(self.cell, self.cell.controller(), 0, self.clock)
            append_rows(self.run.evaluations, EVAL_COLUMNS, rows)
        except BaseException as exc:
            self.stopped(exc)
            raise
        for hook in self.on_evaluation:
            hook(0, rows)
        self.trained_out(0, None)
        return rows


def run_cell(
    cell: Cell,
    train: Callable[[RunSession], None] | None,
    command: str = "",
    on_evaluation: Sequence[Callable[[int, list[dict]], None]] = (),
) -> dict:
    """One cell × seed through its session: skip if complete; else train (``train(session)``,
    the engine's adapter) or evaluate the baseline, then the final evaluations. Returns the
    final status."""
    with RunSession(cell, command, on_evaluation=on_evaluation) as session:
        if session.complete():
            return session.status
        session.prepare()
        if not session.trained():
            if cell.trained:
                assert train is not None, "a learning agent needs an engine"
                train(session)
            else:
                session.baseline()
        try:
            session.finals()
        except BaseException as exc:
            session.stopped(exc)
            raise
        return session.status
