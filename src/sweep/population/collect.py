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

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from sweep.envs.memory import push
from sweep.envs.wagner import WagnerEnvParams, WagnerPOMDP
from sweep.population.schedule import MemberSchedule
from sweep.population.streams import MemberStreams
from sweep.rollouts import split_spec


@dataclass
class Rollout:
    """One member's rollout: its transitions and what happened at which step."""

    member: int
    rows: dict[str, list] = field(default_factory=lambda: {k: [] for k in _FIELDS})
    length: int = 0
    ret: float = 0.0
    episode_end: int | None = None  # env step at which the episode ended (Monitor row)
    stopped: bool = False  # the member reached its budget
    checkpoints: list[tuple[int, int]] = field(default_factory=list)  # (step, rows before)

    def arrays(self, count: int | None = None, dtype=np.float32) -> dict[str, np.ndarray]:
        """The first ``count`` transitions (default all) as (n, width) arrays; actions and
        rewards are kept in float64 (what the env got) until the buffer stores float32."""
        n = len(self.rows["obs"]) if count is None else count
        if n == 0:
            return {k: np.zeros((0, 1), dtype=dtype) for k in self.rows}
        return {k: np.asarray(v[:n], dtype=dtype).reshape(n, -1) for k, v in self.rows.items()}


_FIELDS = ("obs", "action", "reward", "next_obs", "not_done")


class WagnerMembers:
    """Training envs of P members (env specs as ``sweep.config.env_spec`` gives them)."""

    def __init__(self, specs: Sequence[dict]) -> None:
        self.P = len(specs)
        self.params, self.memory, self.samplers = [], [], []
        groups: dict[tuple, list[int]] = {}
        for m, spec in enumerate(specs):
            name, memory, kw = split_spec(spec)
            if name != "wagner":
                raise ValueError(f"the batched population env is Wagner's, not {name!r}")
            params = WagnerEnvParams(**{**kw, "terminate_on_lift": True})
            self.params.append(params)
            self.memory.append(memory)
            self.samplers.append(WagnerPOMDP(params).disturbance)
            key = (memory, dataclasses.replace(params, disturbance="smooth"))
            groups.setdefault(key, []).append(m)
        self.groups = [(WagnerPOMDP(self.params[ms[0]]), np.array(ms)) for ms in groups.values()]
        sizes = {core.obs_size * self.memory[ms[0]] for core, ms in self.groups}
        if len(sizes) != 1:
            raise ValueError(f"members' observation sizes differ: {sorted(sizes)}")
        self.obs_dim = sizes.pop()

    def collect(
        self,
        members: Sequence[int],
        streams: Sequence[MemberStreams],
        schedules: Sequence[MemberSchedule],
        policy: Callable[[np.ndarray], np.ndarray],
        noise_std: float,
    ) -> list[Rollout]:
        """One rollout of each of ``members``; ``policy`` maps obs (P, d) → actions (P, 1)."""
        want = set(int(m) for m in members)
        runs = []
        for core, ms in self.groups:
            sel = np.array([m for m in ms if m in want], dtype=np.int64)
            if len(sel):
                h = np.stack([self.samplers[m].sample(streams[m].env) for m in sel])
                stack = np.zeros((len(sel), self.obs_dim), dtype=np.float32)
                push(stack, core.reset(h).astype(np.float32))
                runs.append((core, sel, stack, np.ones(len(sel), dtype=bool)))
        out = {int(m): Rollout(int(m)) for m in want}
        obs_all = np.zeros((self.P, self.obs_dim), dtype=np.float32)
        while any(alive.any() for *_, alive in runs):
            obs_all[:] = 0.0
            greedy = False
            for _, sel, stack, alive in runs:
                obs_all[sel] = stack
                greedy |= any(not schedules[m].random_action() for m in sel[alive])
            pi = policy(obs_all) if greedy else None
            for core, sel, stack, alive in runs:
                if not alive.any():
                    continue
                a = np.zeros(len(sel))
                for i in np.flatnonzero(alive):
                    m = sel[i]
                    sch, st = schedules[m], streams[m]
                    raw = st.uniform_action() if sch.random_action() else pi[m]
                    a[i] = np.clip(raw + st.action_noise(noise_std, (1,)), -1.0, 1.0)[0]
                old = stack.copy()
                obs, _, reward, violation, _ = core.step(np.clip(a, -1.0, 1.0))
                push(stack, obs.astype(np.float32))
                truncated = core.k >= core.params.n_steps
                for i in np.flatnonzero(alive):
                    self._record(
                        out[int(sel[i])],
                        schedules[sel[i]],
                        old[i],
                        stack[i].copy(),
                        a[i],
                        float(reward[i]),
                        bool(violation[i]),
                        truncated,
                    )
                    alive[i] = out[int(sel[i])].episode_end is None and not out[int(sel[i])].stopped
        return [out[int(m)] for m in members]

    @staticmethod
    def _record(ro: Rollout, sch: MemberSchedule, obs, nxt, a, r, terminated, truncated):
        ro.ret += r
        ro.length += 1
        checkpoint, stop = sch.env_step()
        t = sch.num_timesteps
        if terminated or truncated:
            ro.episode_end = t  # SB3's Monitor row of this step, logged before any stop
        if checkpoint:
            ro.checkpoints.append((t, len(ro.rows["obs"])))
        if stop:
            ro.stopped = True  # SB3 stops before storing this step's transition
            return
        for k, v in zip(_FIELDS, (obs, [a], [r], nxt, [0.0 if terminated else 1.0]), strict=True):
            ro.rows[k].append(v)
