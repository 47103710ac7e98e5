"""The members' training episodes on the batched Wagner core (docs/model.md §2).

Each member trains on its own cell's env (lift termination on, as in training) and draws
its disturbance sequences from its own generator, exactly as ``WagnerEnv.reset`` would
(``core.disturbance.sample(np_random)``); the memory stack is that of ``MemoryWrapper``
(zeros after reset, newest frame last, ``sweep.envs.memory.push``). Members whose envs
differ only in the disturbance share one batched core; an episode of B members is one
``WagnerPOMDP.step`` per agent step, whose rows are independent of each other.

Per step and member (SB3's ``collect_rollouts`` with one env): the action is uniform
random before ``learning_starts``, else the deterministic policy; the exploration noise
N(0, σ²) is added and the sum clipped to [−1, 1]; that clipped action is both what the
env gets and what the buffer stores. A member's rollout ends with its episode (terminated
on lift or truncated at n_steps) or at its step budget.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from sweep.engines.population.schedule import MemberSchedule, step_flags
from sweep.engines.population.streams import MemberStreams
from sweep.envs import build_parts
from sweep.envs.memory import push
from sweep.envs.wagner import WagnerEnvParams, WagnerPOMDP
from sweep.evaluation.rollouts import split_spec


@dataclass
class Rollout:
    """One member's rollout: its transitions and what happened at which step."""

    member: int
    rows: dict[str, np.ndarray] = field(default_factory=dict)  # (n stored, width) each
    length: int = 0
    ret: float = 0.0
    episode_end: int | None = None  # env step at which the episode ended (Monitor row)
    stopped: bool = False  # the member reached its budget
    checkpoints: list[tuple[int, int]] = field(default_factory=list)  # (step, rows before)

    def arrays(self, count: int | None = None, dtype=np.float32) -> dict[str, np.ndarray]:
        """The first ``count`` transitions (default all) as (n, width) arrays; actions and
        rewards are kept in float64 (what the env got) until the buffer stores float32."""
        return {k: np.asarray(v[:count], dtype=dtype) for k, v in self.rows.items()}


class WagnerMembers:
    """Training envs of P members (env specs as ``sweep.cell.config.env_spec`` gives them)."""

    def __init__(self, specs: Sequence[dict]) -> None:
        self.P = len(specs)
        self.params, self.memory, self.samplers, self.obs_sets = [], [], [], []
        groups: dict[tuple, list[int]] = {}
        for m, spec in enumerate(specs):
            name, memory, kw = split_spec(spec)
            if name != "wagner":
                raise ValueError(f"the batched population env is Wagner's, not {name!r}")
            parts = kw.pop("disturbance", None), kw.pop("obs", None)
            dist, obs_set = build_parts(name, *parts, **kw)
            params = WagnerEnvParams(**{**kw, "terminate_on_lift": True})
            self.params.append(params)
            self.memory.append(memory)
            self.samplers.append(dist)
            self.obs_sets.append(obs_set)
            key = (memory, params, obs_set)  # members that differ only in their disturbance
            groups.setdefault(key, []).append(m)
        self.groups = [
            (WagnerPOMDP(self.params[ms[0]], None, self.obs_sets[ms[0]]), np.array(ms))
            for ms in groups.values()
        ]
        sizes = {core.obs_size * self.memory[ms[0]] for core, ms in self.groups}
        if len(sizes) != 1:
            raise ValueError(f"members' observation sizes differ: {sorted(sizes)}")
        self.obs_dim = sizes.pop()

    def collect(
        self,
        members: Sequence[int],
        streams: Sequence[MemberStreams],
        schedules: Sequence[MemberSchedule],
        policy: Callable[[np.ndarray], np.ndarray] | None,
        noise_std: float,
    ) -> list[Rollout]:
        """One rollout of each of ``members``; ``policy`` maps obs (P, d) → actions (P, 1)."""
        want = {int(m) for m in members}
        runs = [
            _GroupRun(self, core, sel, streams, schedules, noise_std)
            for core, ms in self.groups
            if len(sel := np.array([m for m in ms if m in want], dtype=np.int64))
        ]
        obs_all = np.zeros((self.P, self.obs_dim), dtype=np.float32)
        while any(r.alive.any() for r in runs):
            obs_all[:] = 0.0
            greedy = False
            for r in runs:
                obs_all[r.sel] = r.stack
                greedy |= bool((r.alive & (r.t >= r.starts)).any())
            pi = policy(obs_all) if greedy and policy is not None else None
            for r in runs:
                if r.alive.any():
                    r.step(None if pi is None else pi[r.sel, 0])
        out = {}
        for r in runs:
            out.update(r.finish())
        return [out[int(m)] for m in members]


class _GroupRun:
    """The members of one batched core in one rollout, stepped together (vectorised).

    Per member and step, as SB3: action = clip(raw + noise, −1, 1) with raw uniform while
    t < learning_starts (t counted before the step) and the policy's otherwise; then t
    grows by one; a checkpoint is due when t is a multiple of eval_every or t = total; at
    t = total the member stops before its transition is stored. Exploration noise and
    warm-up actions are drawn once per rollout (n_steps of each) from the member's streams.
    """

    def __init__(self, envs: WagnerMembers, core, sel, streams, schedules, noise_std) -> None:
        streams, schedules = [streams[m] for m in sel], [schedules[m] for m in sel]
        self.core, self.sel, self.schedules = core, sel, schedules
        b, n, d = len(sel), core.params.n_steps, envs.obs_dim
        h = np.stack([envs.samplers[m].sample(st.env) for m, st in zip(sel, streams, strict=True)])
        self.stack = np.zeros((b, d), dtype=np.float32)
        push(self.stack, core.reset(h).astype(np.float32))
        self.alive = np.ones(b, dtype=bool)
        self.t = np.array([s.num_timesteps for s in schedules], dtype=np.int64)
        self.starts = np.array([s.learning_starts for s in schedules], dtype=np.int64)
        self.every = np.array([s.eval_every for s in schedules], dtype=np.int64)
        self.total = np.array([s.total for s in schedules], dtype=np.int64)
        self.noise = np.stack([st.action_noise(noise_std, (n,)) for st in streams])
        self.uniform = np.stack([st.uniform_actions(n) for st in streams])
        self.rows = {
            "obs": np.zeros((b, n, d), dtype=np.float32),
            "action": np.zeros((b, n, 1)),
            "reward": np.zeros((b, n, 1)),
            "next_obs": np.zeros((b, n, d), dtype=np.float32),
            "not_done": np.zeros((b, n, 1)),
        }
        self.stored = np.zeros(b, dtype=np.int64)
        self.length = np.zeros(b, dtype=np.int64)
        self.ret = np.zeros(b)
        self.end = np.full(b, -1, dtype=np.int64)
        self.stopped = np.zeros(b, dtype=bool)
        self.checkpoints: list[list[tuple[int, int]]] = [[] for _ in range(b)]

    def step(self, pi: np.ndarray | None) -> None:
        k = self.core.k  # every member of the group started this rollout at k = 0
        alive = self.alive
        random = self.t < self.starts
        raw = self.uniform[:, k] if pi is None else np.where(random, self.uniform[:, k], pi)
        a = np.where(alive, np.clip(raw + self.noise[:, k], -1.0, 1.0), 0.0)
        old = self.stack.copy()
        obs, _, reward, violation, _ = self.core.step(a)
        push(self.stack, obs.astype(np.float32))
        truncated = self.core.k >= self.core.params.n_steps
        terminated = violation
        self.t += alive
        self.length += alive
        self.ret += np.where(alive, reward, 0.0)
        checkpoint, stop = step_flags(self.t, self.every, self.total)
        checkpoint, stop = alive & checkpoint, alive & stop
        ended = alive & (terminated | truncated)
        self.end[ended] = self.t[ended]
        for i in np.flatnonzero(checkpoint):
            self.checkpoints[i].append((int(self.t[i]), int(self.stored[i])))
        keep = np.flatnonzero(alive & ~stop)
        j = self.stored[keep]
        self.rows["obs"][keep, j] = old[keep]
        self.rows["action"][keep, j, 0] = a[keep]
        self.rows["reward"][keep, j, 0] = reward[keep]
        self.rows["next_obs"][keep, j] = self.stack[keep]
        self.rows["not_done"][keep, j, 0] = np.where(terminated[keep], 0.0, 1.0)
        self.stored[keep] += 1
        self.stopped |= stop
        self.alive &= ~(ended | stop)

    def finish(self) -> dict[int, Rollout]:
        out = {}
        for i, m in enumerate(self.sel):
            self.schedules[i].num_timesteps = int(self.t[i])
            n = int(self.stored[i])
            out[int(m)] = Rollout(
                int(m),
                rows={f: v[i, :n] for f, v in self.rows.items()},
                length=int(self.length[i]),
                ret=float(self.ret[i]),
                episode_end=int(self.end[i]) if self.end[i] >= 0 else None,
                stopped=bool(self.stopped[i]),
                checkpoints=self.checkpoints[i],
            )
        return out
