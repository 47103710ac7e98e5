"""``run_population``: train P compatible cells in one process into their run folders.

Each member is one cell × seed in its own run session (:mod:`sweep.ledger.session`): the
same lock, identity, status, checkpoint → evaluate → commit order, verified resume and
final evaluations as an SB3 run, its policies standard SB3 TD3 zips. A member's resume
checkpoint is taken where SB3 takes one, at its next rollout start after an evaluation
step (its updates done, nothing in flight), and holds its networks, Adam state, update
count, replay ring and every random stream, so a relaunch resumes each member exactly;
finished members are skipped. This engine writes nothing into a folder itself.

Compatible cells share the env (Wagner), observation and action sizes and every TD3
setting but the seed; their disturbances, budgets and seeds may differ.
"""

from __future__ import annotations

import dataclasses
import io
import logging
import pickle
import time
from collections.abc import Sequence
from contextlib import ExitStack
from typing import Any

import numpy as np

from sweep.base.config_errors import ConfigError
from sweep.cell.compose import Cell
from sweep.cell.config import EngineConf, check_engine
from sweep.controllers import PolicyController
from sweep.engines.population.buffer import PopulationReplayBuffer
from sweep.engines.population.collect import WagnerMembers
from sweep.engines.population.learner import PopulationTD3, TD3Settings
from sweep.engines.population.progress import PopulationProgress
from sweep.engines.population.sb3_models import (
    load_member,
    member_policy_state,
    restore_member,
    save_member,
)
from sweep.engines.population.schedule import MemberSchedule
from sweep.engines.population.streams import MemberStreams
from sweep.engines.population.trainer import Hooks, PopulationTrainer
from sweep.ledger import faults, signals
from sweep.ledger.session import RunSession

#: The replay file of a member's resume checkpoint: its ring in storage order with
#: ``pos`` and ``size`` (exact); ``/1`` held the rows oldest first (earlier checkpoints).
REPLAY_FORMAT = "sweep.population.replay/2"
REPLAY_FORMAT_ROWS = "sweep.population.replay/1"
TD3_TARGETS = ("sweep.engines.sb3.agents.make_td3", "sweep.training.agents.make_td3")

log = logging.getLogger("sweep.engines.population")


def resolve_device(device: str) -> str:
    """``auto``: cuda where torch sees a GPU, else cpu (the values are checked by
    :func:`sweep.cell.config.check_engine`)."""
    import torch

    if device == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    return device


def cpu_has_bf16() -> bool:
    """Whether this CPU multiplies bf16 in hardware (AMX tiles or AVX512-BF16)."""
    import torch

    try:
        return bool(torch.cpu._is_amx_tile_supported() or torch.cpu._is_avx512_bf16_supported())
    except AttributeError:  # older torch: no probe, assume it does
        return True


def td3_settings(cell: Cell) -> TD3Settings:
    t = cell.agent.params  # the SB3 TD3 arguments of conf/agent/td3.yaml
    return TD3Settings(
        net_arch=tuple(int(n) for n in t["policy_kwargs"]["net_arch"]),
        learning_rate=float(t["learning_rate"]),
        batch_size=int(t["batch_size"]),
        tau=float(t["tau"]),
        gamma=float(t["gamma"]),
        policy_delay=int(t["policy_delay"]),
        target_policy_noise=float(t["target_policy_noise"]),
        target_noise_clip=float(t["target_noise_clip"]),
    )


def compatibility_key(cell: Cell) -> tuple:
    """Cells with equal keys can share one population (the one owner of that rule)."""
    t = cell.agent.params
    consts = tuple(sorted((k, str(v)) for k, v in cell.constants.items()))
    engine = cell.config.engine
    return (
        cell.env,
        cell.config.obs.name,
        cell.memory,
        cell.config.fidelity.name,
        td3_settings(cell),
        t["policy"],
        tuple(t["train_freq"]),
        t["gradient_steps"],
        t["action_noise_std"],
        consts,
        (engine.device, engine.precision),
    )


def population_refusal(cell: Cell) -> str | None:
    """Why ``cell`` cannot train in a population (None: it can)."""
    if not cell.trained:
        return None  # a baseline runs as a single run
    if cell.agent.node.get("_target_") not in TD3_TARGETS:
        return f"engine=population trains TD3 cells, not agent={cell.agent.name} (use engine=sb3)"
    if cell.env != "wagner":
        return "engine=population's batched env is Wagner's; env=viscous trains with engine=sb3"
    if cell.perturbations.get("train"):
        names = ", ".join(p.name for p in cell.perturbations["train"])
        return (
            f"engine=population trains without perturbations, not perturb={names} "
            "(use engine=sb3, or apply=eval)"
        )
    t = cell.agent.params
    if list(t["train_freq"]) != [1, "episode"] or t["gradient_steps"] != -1:
        return "engine=population follows train_freq=[1, episode], gradient_steps=-1"
    return None


class Runner:
    """``engine=population`` (``conf/engine/population.yaml``'s ``_target_``). A sweep goes
    to the population launcher (``hydra_plugins.sweep_population_launcher``); one job is a
    population of one, and a baseline runs as a single SB3-engine run."""

    def refusal(self, cell: Cell) -> str | None:
        return population_refusal(cell)

    def run(self, cell: Cell, command: str = "") -> dict[str, Any]:
        if not cell.trained:
            from sweep.engines.sb3.train import run  # noqa: PLC0415

            return run(cell, command)
        return run_population([cell], cell.config.engine, command)[0]


def check_population(cells: Sequence[Cell]) -> None:
    for cell in cells:
        why = population_refusal(cell)
        if why is not None:
            raise ConfigError(why)
    if len({compatibility_key(c) for c in cells}) > 1:
        raise ConfigError(
            "cells of one population must share env, obs, memory, engine and TD3 settings"
        )


def sb3_model(cell: Cell):
    """SB3's TD3 of a cell (``sweep.engines.sb3.agents``) without allocating its buffer."""
    from stable_baselines3 import TD3

    from sweep.engines.sb3.agents import td3_kwargs

    kw = td3_kwargs(cell)
    buffer_size = kw.pop("buffer_size")
    model = TD3(env=cell.make_env(terminate_on_lift=True), buffer_size=1, **kw)
    model.buffer_size = buffer_size  # what a checkpoint records (and SB3 would allocate)
    return model


def run_population(
    cells: Sequence[Cell], engine: EngineConf | None = None, command: str = ""
) -> list[dict[str, Any]]:
    """Train ``cells`` (their folders ``cell.folder``) as populations of at most
    ``engine.max_population`` members; returns their statuses. Each member goes through
    its own run session (lock, identity, resume, checkpoints, finals), held for the whole
    call, so a second launch of any of them is refused while this one runs."""
    import torch

    eng = engine or (cells[0].config.engine if cells else EngineConf(name="population"))
    check_engine(eng)
    check_population(cells)
    device = resolve_device(eng.device)
    if eng.precision == "bf16" and device == "cpu" and not cpu_has_bf16():
        log.warning(
            "precision=bf16 on a CPU without AMX or AVX512-BF16: torch emulates bf16 matmuls "
            "here (about 10x slower than fp32; bench/README.md)"
        )
    if eng.threads > 0:
        torch.set_num_threads(eng.threads)
    info = {**dataclasses.asdict(eng), "device": device, "members": len(cells)}
    with ExitStack() as stack:
        sessions = [stack.enter_context(RunSession(c, command, engine=info)) for c in cells]
        todo = set()
        for i, s in enumerate(sessions):
            if s.complete():
                continue
            s.prepare()
            if s.trained():
                _finals(s)
            else:
                todo.add(i)
        # The populations are the launch's cells in order, at most max_population each,
        # finished members included: a member's batched arithmetic depends on the
        # population's shape, so a relaunch rebuilds the very populations of the first
        # launch, with the finished members as idle slots, and every member resumes bit
        # for bit.
        size = max(1, eng.max_population)
        for i in range(0, len(sessions), size):
            chunk = list(range(i, min(i + size, len(sessions))))
            active = [j - i for j in chunk if j in todo]
            if active:
                _train([sessions[j] for j in chunk], active, device, eng)
        return [s.run.status() for s in sessions]


def _finals(session: RunSession) -> None:
    try:
        session.finals()
    except BaseException as exc:
        session.stopped(exc)
        raise


def _zip(template, learner, p: int, steps: int, seed: int) -> bytes:
    buf = faults.SaveBuffer()
    save_member(template, learner, p, buf, steps, seed)
    return buf.getvalue()


def _replay_bytes(state: dict[str, np.ndarray]) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, format=np.array(REPLAY_FORMAT), **state)  # type: ignore[arg-type]
    return buf.getvalue()


def _replay_state(data: bytes) -> dict[str, np.ndarray] | None:
    """A member's replay ring (None: the rows-only format of earlier checkpoints)."""
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        fmt = str(z["format"]) if "format" in z else ""
        arrays = {k: z[k] for k in z.files if k != "format"}
    if fmt == REPLAY_FORMAT:
        return arrays
    if fmt == REPLAY_FORMAT_ROWS:
        return None
    raise ValueError(f"not a population replay buffer (format {fmt!r})")


def _train(  # noqa: C901 (one lockstep loop)
    sessions: list[RunSession], active: list[int], device: str, eng: EngineConf
) -> None:
    """Train the ``active`` members of the population ``sessions`` (the others are idle
    slots: finished members of the same population, never collected, never updated)."""
    cells = [s.cell for s in sessions]
    P = len(cells)
    s0 = td3_settings(cells[0])
    template = sb3_model(cells[0])
    envs = WagnerMembers([c.spec(perturb="train", terminate_on_lift=True) for c in cells])
    learner = PopulationTD3(P, envs.obs_dim, 1, s0, device=device, precision=eng.precision)
    capacity = min(
        int(cells[0].agent.params["buffer_size"]), max(c.budget.total_steps for c in cells)
    )
    buffer = PopulationReplayBuffer(P, capacity, envs.obs_dim, 1, device=device)
    streams, schedules = [], []
    for p, (cell, session) in enumerate(zip(cells, sessions, strict=True)):
        sch = MemberSchedule(
            cell.budget.total_steps,
            int(cell.agent.params["learning_starts"]),
            cell.budget.eval_every,
        )
        if p not in active:  # an idle slot: the shape of the population, nothing else
            load_member(learner, p, template.policy.state_dict())
            sch.done, sch.num_timesteps = True, sch.total
            streams.append(MemberStreams(cell.seed))
            schedules.append(sch)
            continue
        resume = session.resume()
        if resume is None:
            load_member(learner, p, sb3_model(cell).policy.state_dict())
            streams.append(MemberStreams(cell.seed))
        else:
            restore_member(learner, p, io.BytesIO(resume.model))
            sch.num_timesteps = resume.step
            st = MemberStreams(cell.seed + resume.step)
            ring = _replay_state(resume.buffer)
            if ring is not None and "streams" in resume.state:
                buffer.load_state(p, ring)
                st.restore(resume.state["streams"])
                sch.log = list(resume.state.get("log", []))
            else:  # a checkpoint of the earlier format: rows only, streams reseeded
                log.warning(
                    "%s: its checkpoint predates exact population resume; the member's "
                    "random streams restart from seed + step",
                    session.label,
                )
                buffer.load_member(p, _rows_of(resume.buffer))
            streams.append(st)
        session.started(sch.num_timesteps)
        schedules.append(sch)
    progress = PopulationProgress(
        [c.budget.total_steps for c in cells],
        [s.num_timesteps for s in schedules],
        cells[0].config.progress,
    )
    t0 = time.perf_counter()
    start = [sch.num_timesteps for sch in schedules]
    pending = [False] * P
    # members that reached a rollout start (and so checkpointed) since SLURM's pre-timeout
    # signal arrived: once every training member has, the job is requeued
    since_signal: set[int] = set()

    def policy(p: int) -> PolicyController:
        template.policy.load_state_dict(member_policy_state(learner, p))
        template.policy.set_training_mode(False)
        return PolicyController(template)

    def checkpoint(p: int, step: int, _snapshot) -> None:
        zipped = _zip(template, learner, p, step, cells[p].seed)
        sessions[p].evaluate(step, zipped, policy(p))
        pending[p] = True

    def commit(p: int) -> None:
        step = schedules[p].num_timesteps
        names = sessions[p].names(step)
        state = {"engine": "population", "streams": streams[p].state(), "log": schedules[p].log}
        files = {
            names["model"]: _zip(template, learner, p, step, cells[p].seed),
            names["buffer"]: _replay_bytes(buffer.member_state(p)),
            names["state"]: pickle.dumps(state),
        }
        sessions[p].commit(step, files)
        pending[p] = False

    def rollout_start(p: int) -> None:
        signalled = signals.requeue.pending is not None
        if signalled:
            pending[p] = True
        if pending[p]:
            commit(p)
        if signalled:
            since_signal.add(p)
            training = [q for q in active if not schedules[q].done]
            if all(q in since_signal for q in training):
                for q in training:
                    sessions[q].requeued()
                signals.requeue.fire()

    def done(p: int) -> None:
        steps = schedules[p].num_timesteps
        rate = (steps - start[p]) / max(time.perf_counter() - t0, 1e-9)
        sessions[p].trained_out(steps, _zip(template, learner, p, steps, cells[p].seed), rate)
        progress.member_done()

    hooks = Hooks(
        episode=lambda p, step, ret, length: sessions[p].episode(step, ret, length),
        checkpoint=checkpoint,
        done=done,
        rollout_start=rollout_start,
    )
    trainer = PopulationTrainer(
        learner, buffer, envs, streams, schedules, cells[0].agent.params["action_noise_std"], hooks
    )
    signals.requeue.deferring = True
    try:
        while not trainer.done():
            trainer.iterate()
            progress.update([sch.num_timesteps for sch in schedules])
    except BaseException as exc:
        signals.requeue.deferring = False
        for p, session in enumerate(sessions):
            if p in active and not schedules[p].done:
                session.stopped(exc)
        raise
    finally:
        progress.close()
    signals.requeue.release(*(sessions[p] for p in active))
    for p in active:
        _finals(sessions[p])
    log.info("population of %d done: %s", P, np.round(trainer.timing.update_s, 1))


def _rows_of(data: bytes) -> dict[str, np.ndarray]:
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        return {k: z[k] for k in z.files if k != "format"}
