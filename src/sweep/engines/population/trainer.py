"""The lockstep loop: every member on its own SB3 schedule, all updates batched.

SB3 alternates, per member, one rollout (an episode, weights fixed) and as many updates
as it had steps. Here a member whose updates are all done collects its next rollout at
once (a rollout only reads the member's fixed weights, so when it runs does not matter),
and then owes that many updates; each iteration runs one batched gradient step for every
member that owes one. Members whose episodes end at different steps (lift termination)
therefore keep SB3's schedule exactly, and all of them still share each batched update.

``hooks`` (all optional) see the run from outside: ``episode(member, step, return,
length)``, ``checkpoint(member, step, snapshot)`` with ``snapshot()`` the member's replay
contents as SB3 would hold them at that step, ``done(member)``, and ``rollout_start(member)``
before each of its rollouts (nothing in flight: where resume checkpoints are taken).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import torch

from sweep.engines.population.buffer import PopulationReplayBuffer
from sweep.engines.population.collect import Rollout, WagnerMembers
from sweep.engines.population.learner import PopulationTD3
from sweep.engines.population.schedule import MemberSchedule
from sweep.engines.population.streams import MemberStreams


@dataclass
class Hooks:
    episode: Callable[[int, int, float, int], None] | None = None
    checkpoint: Callable[[int, int, Callable[[], dict]], None] | None = None
    done: Callable[[int], None] | None = None
    # a member about to collect its next rollout: its updates are done and nothing is in
    # flight (the resume checkpoint's boundary, as SB3's rollout start)
    rollout_start: Callable[[int], None] | None = None


@dataclass
class Timing:
    """Where the time goes (seconds) and how much work was done."""

    collect_s: float = 0.0
    update_s: float = 0.0
    env_steps: int = 0
    policy_env_steps: int = 0  # steps after learning_starts (the learning phase)
    updates: int = 0  # member gradient steps
    iterations: int = 0  # batched updates
    extra: dict = field(default_factory=dict)


class PopulationTrainer:
    def __init__(
        self,
        learner: PopulationTD3,
        buffer: PopulationReplayBuffer,
        envs: WagnerMembers,
        streams: Sequence[MemberStreams],
        schedules: Sequence[MemberSchedule],
        action_noise_std: float,
        hooks: Hooks | None = None,
    ) -> None:
        self.learner, self.buffer, self.envs = learner, buffer, envs
        self.streams, self.schedules = list(streams), list(schedules)
        self.noise_std = action_noise_std
        self.hooks = hooks or Hooks()
        self.P = learner.P
        self.timing = Timing()
        self._obs_t = torch.zeros(self.P, 1, envs.obs_dim, device=learner.device)
        self._blocks: dict[int, list] = {}  # per member: replay indices, noise, next row

    # -- collection --------------------------------------------------------------------
    def policy(self, obs: np.ndarray) -> np.ndarray:
        """Deterministic actions of all members for obs (P, d) (one row each)."""
        self._obs_t.copy_(torch.from_numpy(obs)[:, None, :])
        return self.learner.act(self._obs_t)[:, 0, :].cpu().numpy()

    def collect(self, members: Sequence[int]) -> None:
        if self.hooks.rollout_start:
            for m in members:
                self.hooks.rollout_start(int(m))
        t0 = time.perf_counter()
        rollouts = self.envs.collect(
            members, self.streams, self.schedules, self.policy, self.noise_std
        )
        for ro in rollouts:
            self._finish_rollout(ro)
        self.timing.collect_s += time.perf_counter() - t0

    def _finish_rollout(self, ro: Rollout) -> None:
        m, sch = ro.member, self.schedules[ro.member]
        n = len(ro.rows["obs"]) + (1 if ro.stopped else 0)
        self.timing.env_steps += n
        self.timing.policy_env_steps += max(0, min(n, sch.num_timesteps - sch.learning_starts))
        events: list[tuple[int, int, tuple[str, int | None]]]
        events = [(s, 1, ("checkpoint", k)) for s, k in ro.checkpoints]
        if ro.episode_end is not None:
            events.append((ro.episode_end, 0, ("episode", None)))
        for step, _, (kind, k) in sorted(events):
            if kind == "episode" and self.hooks.episode:
                self.hooks.episode(m, step, round(ro.ret, 6), ro.length)
            elif kind == "checkpoint" and self.hooks.checkpoint and k is not None:
                self.hooks.checkpoint(m, step, self._snapshot(m, ro, k))
        self.buffer.add(m, ro.arrays())
        if ro.stopped:
            sch.stop()
            if self.hooks.done:
                self.hooks.done(m)
        else:
            sch.end_episode(ro.length)

    def _snapshot(self, m: int, ro: Rollout, k: int) -> Callable[[], dict]:
        def rows() -> dict:
            old = self.buffer.member_rows(m)
            if k == 0:
                return old
            new = ro.arrays(k)
            both = {f: np.concatenate([old[f], new[f]]) for f in old}
            return {f: v[-self.buffer.capacity :] for f, v in both.items()}

        return rows

    # -- updates -------------------------------------------------------------------------
    def update(self, train: np.ndarray) -> None:
        t0 = time.perf_counter()
        s = self.learner.s
        n, a_dim = s.batch_size, self.learner.action_dim
        idx = np.zeros((self.P, n), dtype=np.int64)
        noise = np.zeros((self.P, n, a_dim), dtype=np.float32)
        for m in np.flatnonzero(train):
            idx[m], noise[m] = self._draw(int(m), n, a_dim)
        eps = torch.from_numpy(noise).to(self.learner.device, non_blocking=True)
        self.learner.update(self.buffer.sample(idx), eps, train)
        for m in np.flatnonzero(train):
            self.schedules[m].owed -= 1
        self.timing.update_s += time.perf_counter() - t0
        self.timing.updates += int(train.sum())
        self.timing.iterations += 1

    def _draw(self, m: int, n: int, a_dim: int) -> tuple[np.ndarray, np.ndarray]:
        """Member m's replay indices and target noise for its next update.

        Drawn for the member's whole block of owed updates at once: the buffer does not
        change within a block (it grows only when a rollout ends, and a rollout starts
        only once the block is done), so this is the same distribution as drawing per
        update, with one generator call per block instead of one per update.
        """
        block = self._blocks.get(m)
        if block is None or block[2] >= len(block[0]):
            k = self.schedules[m].owed
            st = self.streams[m]
            idx = st.replay_indices(int(self.buffer.size[m]), k * n).reshape(k, n)
            eps = st.target_noise(self.learner.s.target_policy_noise, (k, n, a_dim))
            block = self._blocks[m] = [idx, eps, 0]
        i = block[2]
        block[2] += 1
        return block[0][i], block[1][i]

    # -- the loop ------------------------------------------------------------------------
    def done(self) -> bool:
        return all(s.done for s in self.schedules)

    def iterate(self) -> None:
        """Collect for every member that owes no update (until it owes some or is done),
        then one batched update of all members that owe one."""
        need = [m for m, s in enumerate(self.schedules) if not s.done and s.owed == 0]
        while need:
            self.collect(need)
            need = [m for m in need if not self.schedules[m].done and self.schedules[m].owed == 0]
        train = np.array([not s.done and s.owed > 0 for s in self.schedules])
        if train.any():
            self.update(train)

    def run(self, until: Callable[[], bool] | None = None) -> None:
        while not self.done() and not (until is not None and until()):
            self.iterate()
