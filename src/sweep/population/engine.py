"""``run_population``: train P compatible cells in one process into their run folders.

Each member is one cell × seed with the unchanged run-folder contract
(docs/run-folder.md): the same files as ``sweep.training.run.run_cell`` writes, its
checkpoints standard SB3 TD3 zips. A relaunch resumes every unfinished member from its
latest complete checkpoint (the replay buffer, Adam state and update count included;
fresh random streams seeded with seed + step, where a single SB3 run restores its streams
exactly) and skips the finished ones.

Compatible cells share the env (Wagner), observation and action sizes and every TD3
setting but the seed; their disturbances, budgets and seeds may differ.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sweep.config import SweepConfig, env_spec, validate
from sweep.population.buffer import PopulationReplayBuffer
from sweep.population.collect import WagnerMembers
from sweep.population.learner import PRECISIONS, PopulationTD3, TD3Settings
from sweep.population.progress import PopulationProgress
from sweep.population.rundirs import MemberRun
from sweep.population.sb3_models import (
    load_member,
    member_policy_state,
    restore_member,
    save_member,
)
from sweep.population.schedule import MemberSchedule
from sweep.population.streams import MemberStreams
from sweep.population.trainer import Hooks, PopulationTrainer

log = logging.getLogger("sweep.population")


@dataclass
class EngineConf:
    """The ``engine`` config group (``conf/engine/population.yaml``)."""

    name: str = "population"  # sb3 | population
    device: str = "auto"  # auto | cpu | cuda
    precision: str = "fp32"  # fp32 | bf16
    max_population: int = 30  # members per process
    threads: int = 0  # torch threads of the process (0: torch's default)


def resolve_device(device: str) -> str:
    import torch

    if device == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if device not in ("cpu", "cuda"):
        raise ValueError(f"engine.device must be auto, cpu or cuda, got {device!r}")
    return device


def cpu_has_bf16() -> bool:
    """Whether this CPU multiplies bf16 in hardware (AMX tiles or AVX512-BF16)."""
    import torch

    try:
        return bool(torch.cpu._is_amx_tile_supported() or torch.cpu._is_avx512_bf16_supported())
    except AttributeError:  # older torch: no probe, assume it does
        return True


def td3_settings(cfg: SweepConfig) -> TD3Settings:
    t = cfg.agent.params  # the SB3 TD3 arguments of conf/agent/td3.yaml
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


def compatibility_key(cfg: SweepConfig) -> tuple:
    """Cells with equal keys can share one population."""
    t = cfg.agent.params
    spec = env_spec(cfg)
    return (
        cfg.env.name,
        cfg.obs.name,
        cfg.memory,
        cfg.fidelity.name,
        td3_settings(cfg),
        t["policy"],
        tuple(t["train_freq"]),
        t["gradient_steps"],
        t["action_noise_std"],
        tuple(sorted((k, str(v)) for k, v in spec.items() if k != "disturbance")),
    )


def check_population(cfgs: Sequence[SweepConfig]) -> None:
    for cfg in cfgs:
        validate(cfg)
        if cfg.agent.node.get("_target_") != "sweep.training.agents.make_td3":
            raise ValueError(f"the population engine trains TD3 cells, not agent={cfg.agent.name}")
        if cfg.env.name != "wagner":
            raise ValueError(
                "the population engine's batched env is Wagner's (viscous: engine=sb3)"
            )
        t = cfg.agent.params
        if list(t["train_freq"]) != [1, "episode"] or t["gradient_steps"] != -1:
            raise ValueError(
                "the population engine follows train_freq=[1, episode], gradient_steps=-1"
            )
    keys = {compatibility_key(c) for c in cfgs}
    if len(keys) > 1:
        raise ValueError("cells of one population must share env, obs, memory and TD3 settings")


def sb3_model(cfg: SweepConfig):
    """SB3's TD3 of a cell (``sweep.training.agents``) without allocating its buffer."""
    from stable_baselines3 import TD3

    from sweep.envs import make_env
    from sweep.training.agents import td3_kwargs

    kw = td3_kwargs(cfg)
    buffer_size = kw.pop("buffer_size")
    model = TD3(env=make_env(**env_spec(cfg, terminate_on_lift=True)), buffer_size=1, **kw)
    model.buffer_size = buffer_size  # what a checkpoint records (and SB3 would allocate)
    return model


def run_population(
    cfgs: Sequence[SweepConfig],
    out_dirs: Sequence[str | Path],
    engine_cfg: EngineConf | None = None,
    command: str = "",
) -> list[dict[str, Any]]:
    """Train the cells ``cfgs`` into ``out_dirs`` as one population; returns their statuses."""
    import torch

    eng = engine_cfg or EngineConf()
    if eng.precision not in PRECISIONS:
        raise ValueError(f"engine.precision must be one of {PRECISIONS}, got {eng.precision!r}")
    if len(cfgs) != len(out_dirs):
        raise ValueError("one run folder per cell")
    check_population(cfgs)
    device = resolve_device(eng.device)
    if eng.precision == "bf16" and device == "cpu" and not cpu_has_bf16():
        log.warning(
            "precision=bf16 on a CPU without AMX or AVX512-BF16: torch emulates bf16 matmuls "
            "here (about 10x slower than fp32; bench/README.md)"
        )
    if eng.threads > 0:
        torch.set_num_threads(eng.threads)
    engine = {**dataclasses.asdict(eng), "device": device, "members": len(cfgs)}
    template = sb3_model(cfgs[0]) if cfgs else None
    runs: list[MemberRun] = []
    for cfg, out in zip(cfgs, out_dirs, strict=True):
        runs.append(MemberRun(cfg, out, command, engine, save_fn=None))
    todo = []
    for i, r in enumerate(runs):
        if r.complete():
            log.info("skip %s: done (%s steps)", r.label, r.status.get("steps"))
        elif r.finished():
            r.final_evaluations()
        else:
            todo.append(i)
    size = max(1, eng.max_population)
    for i in range(0, len(todo), size):  # at most max_population members at a time
        _train(cfgs, runs, todo[i : i + size], template, device, eng)
    return [r.run.status() for r in runs]


def _train(cfgs, runs, todo, template, device, eng) -> None:  # noqa: C901 (one lockstep loop)
    cfgs = [cfgs[i] for i in todo]
    runs = [runs[i] for i in todo]
    P = len(cfgs)
    s = td3_settings(cfgs[0])
    envs = WagnerMembers([env_spec(c, terminate_on_lift=True) for c in cfgs])
    learner = PopulationTD3(P, envs.obs_dim, 1, s, device=device, precision=eng.precision)
    capacity = min(int(cfgs[0].agent.params["buffer_size"]), max(c.total_steps for c in cfgs))
    buffer = PopulationReplayBuffer(P, capacity, envs.obs_dim, 1, device=device)
    streams, schedules = [], []

    def controller(p: int):
        def load():
            template.policy.load_state_dict(member_policy_state(learner, p))
            template.policy.set_training_mode(False)
            return template

        return load

    for p, (cfg, r) in enumerate(zip(cfgs, runs, strict=True)):
        r.model.save_fn = lambda path, p=p, cfg=cfg: save_member(
            template, learner, p, path, runs[p].model.num_timesteps, cfg.seed
        )
        latest = r.start(controller(p))
        sch = MemberSchedule(
            cfg.total_steps, int(cfg.agent.params["learning_starts"]), cfg.scale.eval_every
        )
        if latest is None:
            load_member(learner, p, sb3_model(cfg).policy.state_dict())
            streams.append(MemberStreams(cfg.seed))
        else:
            log.info("resume %s from step %d", r.label, latest)
            restore_member(learner, p, r.run.resume_model(latest))
            buffer.load_member(p, r.replay_rows(latest))
            sch.num_timesteps = latest
            streams.append(MemberStreams(cfg.seed + latest))
            if r.evaluation_missing(latest):
                r.evaluate_only(latest)
        schedules.append(sch)
    progress = PopulationProgress(
        [c.total_steps for c in cfgs], [s.num_timesteps for s in schedules], cfgs[0].progress
    )
    t0 = time.perf_counter()
    start = [sch.num_timesteps for sch in schedules]

    def done(p: int) -> None:
        rate = (schedules[p].num_timesteps - start[p]) / max(time.perf_counter() - t0, 1e-9)
        runs[p].finish(schedules[p].num_timesteps, rate)
        progress.member_done()

    hooks = Hooks(
        episode=lambda p, step, ret, length: runs[p].episode(step, ret, length),
        checkpoint=lambda p, step, snap: runs[p].checkpoint(step, snap),
        done=done,
    )
    trainer = PopulationTrainer(
        learner, buffer, envs, streams, schedules, cfgs[0].agent.params["action_noise_std"], hooks
    )
    try:
        while not trainer.done():
            trainer.iterate()
            progress.update([sch.num_timesteps for sch in schedules])
    except BaseException as exc:
        for p, r in enumerate(runs):
            if not schedules[p].done:
                r.fail(exc)
        raise
    finally:
        progress.close()
    for r in runs:
        r.final_evaluations()
    log.info("population of %d done: %s", P, np.round(trainer.timing.update_s, 1))
