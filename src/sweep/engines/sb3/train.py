"""Train one TD3 or SAC cell with SB3 through its run session (the reference engine).

``train(session)`` builds the model (or loads the session's resume checkpoint: model,
replay buffer and every random state, so the resumed run's rows and model are bit for
bit those of an uninterrupted run), then runs SB3's own ``learn`` with the callbacks
that hand checkpoints to the session (:mod:`sweep.engines.sb3.callbacks`).
"""

from __future__ import annotations

import io
import logging
import time

from sweep.cell.compose import Cell
from sweep.engines.sb3.agents import algorithm_class
from sweep.engines.sb3.callbacks import (
    CheckpointEvalCallback,
    ProgressCallback,
    TrainEpisodeLog,
)
from sweep.engines.sb3.state import EpisodeStart, load_buffer, restore_state
from sweep.engines.sb3.tensorboard import open_log
from sweep.ledger import signals
from sweep.ledger.session import RunSession, run_cell

log = logging.getLogger("sweep.train")


def train(session: RunSession) -> None:
    """Train the session's cell to its budget; the session records every row and state."""
    cell = session.cell
    cfg = cell.config
    total = cell.budget.total_steps
    env = EpisodeStart(cell.make_env(terminate_on_lift=True))
    resume = session.resume()
    if resume is None:
        model = cell.make_agent(env)
        start = 0
    else:
        sb3_class = algorithm_class(str(cell.agent.get("algorithm", "TD3")))
        model = sb3_class.load(io.BytesIO(resume.model), env=env, device="cpu")
        load_buffer(model.replay_buffer, resume.buffer)
        restore_state(model, resume.state)  # last: loading reseeds every generator
        start = resume.step
    # logger=none: SB3 logs nothing (our logs are the run folder's CSV files);
    # logger=tensorboard: SB3's scalars and ours in event files (sweep.engines.sb3.tensorboard)
    tb = open_log(cfg.logger, session.run.path)
    model.set_logger(tb.sb3_logger())
    session.started(start)
    progress = ProgressCallback(total, start, session.label, cfg.progress)
    session.on_evaluation += [progress.set_eval, tb.log_evaluations]
    callbacks = [
        TrainEpisodeLog(session),
        CheckpointEvalCallback(session, cell.budget.eval_every, total),
        progress,
        *tb.callbacks(),
    ]
    t_start = time.perf_counter()
    try:
        if total > start:
            model.learn(
                total - start,
                callback=callbacks,
                reset_num_timesteps=resume is None,
                progress_bar=False,
            )
        buf = io.BytesIO()
        model.save(buf)
        rate = (model.num_timesteps - start) / max(time.perf_counter() - t_start, 1e-9)
        session.trained_out(int(model.num_timesteps), buf.getvalue(), rate)
        signals.requeue.release(session)  # deferring since training started (callbacks)
    except BaseException as exc:
        signals.requeue.deferring = False
        tb.close()
        session.stopped(exc)
        raise
    tb.close()
    log.info(
        "%s done: %d steps (%.0f steps/s this launch)", session.label, model.num_timesteps, rate
    )


def run(cell: Cell, command: str = "") -> dict:
    """One cell × seed with this engine (a baseline is evaluated instead, its step-0
    evaluation logged like a checkpoint's with ``logger=tensorboard``)."""
    import torch

    torch.set_num_threads(max(1, cell.config.torch_threads))

    def baseline_log(step: int, rows: list[dict]) -> None:
        tb = open_log(cell.config.logger, cell.folder)
        tb.log_evaluations(step, rows)
        tb.close()

    return run_cell(cell, train, command, on_evaluation=[] if cell.trained else [baseline_log])


class Runner:
    """``engine=sb3`` (``conf/engine/sb3.yaml``'s ``_target_``): any cell, one process."""

    def refusal(self, cell: Cell) -> str | None:
        return None

    def run(self, cell: Cell, command: str = "") -> dict:
        return run(cell, command)
