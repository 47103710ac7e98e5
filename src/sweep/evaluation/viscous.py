"""Batched evaluation of controllers on the viscous env (the ``backend="torch"`` path of
:func:`sweep.evaluation.rollouts.evaluate`).

Same signature, records and series as :func:`sweep.evaluation.rollouts.evaluate_sequential`: episode
``seed`` means the member's generator is seeded with it (``ViscousEnv.reset(seed=seed)``),
so both paths see the same pulses; the memory stack, the controller's batch ``predict``
and the per-step infos (vorticity snapshots included) are those of the gymnasium path.
Episodes run in waves of up to ``batch`` members through :class:`ViscousBatch`: all
members of a wave start together (``controller.reset(B)``, so controllers with an internal
state work as in the Wagner batched path) and a member whose episode has ended is held
still until the wave is over.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from gymnasium.utils import seeding

from sweep.envs import build_parts
from sweep.envs.memory import push
from sweep.envs.viscous import ViscousEnvParams
from sweep.envs.viscous_vector import ViscousBatch
from sweep.evaluation.records import _record, split_spec

#: members per wave by device (bench/README.md: per-flow cost falls up to B = 32 on the CPU)
DEFAULT_BATCH = {"cpu": 32, "cuda": 256}


def evaluate_viscous_batched(
    controller,
    spec: dict[str, Any],
    seeds,
    terminate_on_lift: bool = False,
    series: int = 0,
    batch: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[list[dict[str, Any]], list[dict[str, np.ndarray]]]:
    """Records of each episode and the time series of the first ``series`` episodes;
    ``progress(done, total)`` after each wave of ``batch`` episodes."""
    name, memory, kw = split_spec(spec)
    if name != "viscous":
        raise ValueError(f"batched viscous evaluation needs env='viscous', not {name!r}")
    kw["terminate_on_lift"] = terminate_on_lift
    disturbance, obs = kw.pop("disturbance", None), kw.pop("obs", None)
    fidelity, forcing = kw.pop("fidelity", "paper"), kw.pop("forcing", None)
    parts = build_parts(name, disturbance, obs, fidelity, forcing, **kw)
    params = ViscousEnvParams(**kw)
    seeds = [int(s) for s in seeds]
    batch = batch or DEFAULT_BATCH.get(params.device.split(":")[0], 8)
    records: list[dict[str, Any]] = []
    all_series: list[dict[str, Any]] = []
    cores: dict[int, ViscousBatch] = {}
    for lo in range(0, len(seeds), batch):
        wave = seeds[lo : lo + batch]
        b = len(wave)
        if b not in cores:
            cores[b] = ViscousBatch(b, params, *parts)
        for seed, (ret, length, terminated, infos) in zip(
            wave, _run_wave(cores[b], controller, wave, memory), strict=True
        ):
            snapshots = infos[-1].pop("vorticity", None)
            cols = {k: np.array([inf[k] for inf in infos]) for k in infos[0]}
            if snapshots is not None:
                cols["vorticity"] = snapshots
            records.append(_record(seed, ret, length, terminated, cols, params.tau))
            if len(all_series) < series:
                all_series.append(cols)
        if progress is not None:
            progress(len(records), len(seeds))
    return records, all_series


def _run_wave(core: ViscousBatch, controller, seeds, memory):
    """[(return, length, terminated, infos)] of one episode per member."""
    b = len(seeds)
    obs, _ = core.reset(range(b), [seeding.np_random(s)[0] for s in seeds])
    stack = np.zeros((b, core.obs_set.size * memory), dtype=np.float32)
    push(stack, obs)
    controller.reset(b)
    alive = np.ones(b, dtype=bool)
    ret, length = np.zeros(b), np.zeros(b, dtype=int)
    terminated = np.zeros(b, dtype=bool)
    infos: list[list[dict[str, Any]]] = [[] for _ in range(b)]
    while alive.any():
        action, _ = controller.predict(stack, deterministic=True)
        action = np.where(alive[:, None], np.asarray(action).reshape(b, 1), 0.0)
        obs, r, term, trunc, step_infos = core.step(action, alive)
        live = np.flatnonzero(alive)
        rows = stack[live]
        push(rows, obs[live])
        stack[live] = rows
        for i in live:
            ret[i] += r[i]
            length[i] += 1
            infos[i].append(step_infos[i])
        terminated |= alive & term
        alive &= ~(term | trunc)
    return [(ret[i], length[i], terminated[i], infos[i]) for i in range(b)]
