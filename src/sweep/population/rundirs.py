"""A member's run folder (docs/run-folder.md), written through the single-run pieces.

Everything that touches a member's folder is here, so run-folder changes land in one
place: the checkpoint is ``sweep.training.callbacks.CheckpointEvalCallback.checkpoint``
itself (model zip, replay buffer, the ``latest.json`` commit, evaluation rows), driven
through a :class:`MemberModel` that stands where SB3's model would; training episodes go
through ``TrainEpisodeLog``; evaluations through ``sweep.training.run.checkpoint_rows``.
The replay file ``buffer_<step>.npz`` holds the member's filled buffer rows
(a dict of arrays), which is what a population resume reads.
"""

from __future__ import annotations

import io
import os
import pickle
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from sweep.config import SweepConfig
from sweep.controllers import PolicyController
from sweep.training import checkpoint
from sweep.training.callbacks import CheckpointEvalCallback, Clock, TrainEpisodeLog
from sweep.training.final import final_evaluate
from sweep.training.run import checkpoint_rows, finals_done, finish_storage, write_config
from sweep.training.rundir import EVAL_COLUMNS, TRAIN_COLUMNS, RunDir, read_csv, truncate_rows

REPLAY_FORMAT = "sweep.population.replay/1"


class MemberModel:
    """What the SB3 callbacks see of a member: ``num_timesteps``, ``save``,
    ``save_replay_buffer``. ``save_fn(path)`` writes the member's SB3 TD3 zip;
    ``snapshot()`` returns its replay rows at the checkpoint being taken."""

    def __init__(self, save_fn: Callable[[Path], None]) -> None:
        self.num_timesteps = 0
        self.save_fn = save_fn
        self.snapshot: Callable[[], dict[str, np.ndarray]] | None = None

    def save(self, path) -> None:
        """Write the member's SB3 TD3 zip to a path or a binary file object."""
        self.save_fn(path)

    def replay_bytes(self) -> bytes:
        """The member's filled replay rows at the checkpoint being taken (``.npz``)."""
        rows = self.snapshot() if self.snapshot is not None else {}
        buf = io.BytesIO()
        np.savez(buf, format=np.array(REPLAY_FORMAT), **rows)  # type: ignore[arg-type]
        return buf.getvalue()


def load_replay_rows(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as data:
        if "format" not in data or str(data["format"]) != REPLAY_FORMAT:
            raise ValueError(f"{path} is not a population replay buffer")
        return {k: data[k] for k in data.files if k != "format"}


class MemberRun:
    """One member's run folder across launches."""

    def __init__(
        self, cfg: SweepConfig, out_dir, command: str, engine: dict[str, Any], save_fn
    ) -> None:
        self.cfg, self.run = cfg, RunDir(out_dir)
        self.label = f"{Path(out_dir).parent.name}/{Path(out_dir).name}"
        self.command, self.engine = command, engine
        self.model = MemberModel(save_fn)
        self.status = self.run.status()
        self.latest: int | None = None
        self.clock = Clock()
        # set by start():
        self.ckpt: CheckpointEvalCallback
        self.episodes: TrainEpisodeLog
        self.controller_fn: Callable[[], Any]

    # -- state ------------------------------------------------------------------------
    def finished(self) -> bool:
        return self.status.get("state") == "done"

    def complete(self) -> bool:
        return self.finished() and finals_done(self.run, self.cfg)

    def start(self, controller_fn: Callable[[], Any]) -> int | None:
        """Prepare the folder for training; returns the step to resume from (or None)."""
        run, cfg = self.run, self.cfg
        run.path.mkdir(parents=True, exist_ok=True)
        write_config(run, cfg, self.command)
        self.controller_fn = controller_fn
        latest = run.latest_checkpoint()
        if latest is None:
            for f in (run.evaluations, run.train_episodes):
                f.unlink(missing_ok=True)
        else:
            truncate_rows(run.evaluations, EVAL_COLUMNS, lambda r: int(r["step"]) <= latest)
            truncate_rows(run.train_episodes, TRAIN_COLUMNS, lambda r: int(r["step"]) <= latest)
        self.latest = latest
        self.clock = Clock(float(self.status.get("wall_time", 0.0)) if latest is not None else 0.0)
        self.model.num_timesteps = latest or 0
        self.ckpt = CheckpointEvalCallback(
            run,
            cfg.scale.eval_every,
            cfg.total_steps,
            self._evaluate,
            self.clock,
            keep_every=cfg.keep_every,
            on_checkpoint=self._on_checkpoint,
        )
        self.ckpt.model = self.model  # type: ignore[assignment]  # a stand-in for SB3's model
        self.episodes = TrainEpisodeLog(run, self.clock, episode0=len(read_csv(run.train_episodes)))
        self.episodes.model = self.model  # type: ignore[assignment]
        self.status = run.write_status(
            state="running",
            steps=latest or 0,
            total_steps=cfg.total_steps,
            wall_time=self.clock(),
            error=None,
            launches=int(self.status.get("launches", 0)) + 1,
            pid=os.getpid(),
            launched_unix=time.time(),
            engine=self.engine,
        )
        return latest

    def replay_rows(self, step: int) -> dict[str, np.ndarray]:
        return load_replay_rows(self.run.replay_buffer(step))

    def evaluation_missing(self, step: int) -> bool:
        return not any(int(r["step"]) == step for r in read_csv(self.run.evaluations))

    # -- events -------------------------------------------------------------------------
    def _evaluate(self, model, step: int) -> list[dict]:
        return checkpoint_rows(self.cfg, PolicyController(self.controller_fn()), step, self.clock)

    def _on_checkpoint(self, step: int, rows: list[dict]) -> None:
        self.flush(step)
        self.run.write_status(state="running", steps=step, wall_time=round(self.clock(), 3))

    def episode(self, step: int, ret: float, length: int) -> None:
        self.model.num_timesteps = step
        self.episodes.update_locals({"infos": [{"episode": {"r": ret, "l": length}}]})
        self.episodes.on_step()

    def flush(self, upto: int | None = None) -> None:
        """Append the pending training-episode rows (those up to step ``upto``)."""
        log = self.episodes
        if upto is None:
            log.flush()
            return
        keep = [r for r in log.rows if r["step"] > upto]
        log.rows = [r for r in log.rows if r["step"] <= upto]
        log.flush()
        log.rows = keep

    def checkpoint(self, step: int, snapshot: Callable[[], dict]) -> list[dict]:
        self.model.num_timesteps = step
        self.model.snapshot = snapshot
        try:
            rows = self.ckpt.checkpoint(step)  # model_<step>.zip and the evaluation rows
            self._commit(step)
            return rows
        finally:
            self.model.snapshot = None

    def _commit(self, step: int) -> None:
        """The member's resume checkpoint at ``step`` under the run folder's protocol
        (docs/run-folder.md): model, replay rows, and a marker written last. A population
        checkpoint sits where no episode of the member is in flight; after a resume the
        member's random streams restart from seed + step (not bit-identical to going on)."""
        self.flush(step)
        model = self.run.checkpoint_path(step).read_bytes()
        files = {
            self.run.resume_model(step).name: model,
            self.run.replay_buffer(step).name: self.model.replay_bytes(),
            self.run.resume_state(step).name: pickle.dumps({"engine": "population"}),
        }
        info = {"wall_time": round(self.clock(), 3), "episodes": self.episodes.episode}
        checkpoint.commit_files(self.run, step, files, {**info, "eval_step": step})
        checkpoint.prune(self.run, {s for s in (step, self.latest) if s is not None})
        self.latest = step

    def evaluate_only(self, step: int) -> None:
        """Evaluation rows of a committed checkpoint whose rows were lost in a kill."""
        from sweep.training.rundir import append_rows

        rows = self._evaluate(None, step)
        append_rows(self.run.evaluations, EVAL_COLUMNS, rows)
        self._on_checkpoint(step, rows)

    def finish(self, steps: int, rate: float) -> dict[str, Any]:
        self.flush()
        self.model.save(self.run.model)
        self.status = self.run.write_status(
            state="done",
            steps=int(steps),
            wall_time=round(self.clock(), 3),
            steps_per_s=round(rate, 1),
            finished_unix=time.time(),
        )
        finish_storage(self.run, self.cfg)  # the resume checkpoints go, as for a single run
        return self.status

    def fail(self, exc: BaseException) -> None:
        if self.episodes is not None:
            self.flush()
        state = "interrupted" if isinstance(exc, KeyboardInterrupt) else "failed"
        self.status = self.run.write_status(
            state=state, wall_time=round(self.clock(), 3), error=f"{type(exc).__name__}: {exc}"
        )

    def final_evaluations(self) -> None:
        for fe in self.cfg.final_evals:
            final_evaluate(
                self.run.path,
                fe.disturbance,
                fe.episodes,
                series=fe.series,
                terminate_on_lift=fe.terminate_on_lift,
                vorticity=fe.vorticity,
                seed_base=self.cfg.final_seed_base,
                skip_existing=True,
            )
