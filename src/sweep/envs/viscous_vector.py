"""The viscous POMDP (docs/model.md §3) for B episodes at once, on the batched solver.

``ViscousBatch`` is :class:`~sweep.envs.viscous.ViscousEnv`'s step for B members advanced
together by :class:`sweep.flow.batched.BatchedPlateSolver` (built from the same cached
operators and steady state): the same :class:`ViscousEnvParams`, observation set object
(its ``viscous_values`` of each member's last solver output), ``reward`` and
``violations`` functions, disturbance object (pulses drawn per episode from the member's
own generator), power, delayed lift, lift limit only with ``terminate_on_lift``,
truncation after ``n_steps`` and solver blow-ups as violations (a diverged member is frozen
by the solver and ends its episode; the others go on). Member b's episode equals
``ViscousEnv``'s for the same seed; observations are float32 in both (its float64 sources
agree to round-off).

``ViscousVectorEnv(num_envs, memory=1, disturbance=…, obs=…, fidelity=…, **constants)``
takes ``make_env("viscous", …)``'s arguments and wraps the batch in gymnasium's
``VectorEnv`` conventions: batched observations (B, memory·d) float32, rewards (B,)
float64, terminations and truncations (B,) bool, infos as a dict of arrays with ``_key``
masks (gymnasium's own aggregation), next-step autoreset (``metadata["autoreset_mode"]``):
the call after a member's episode ends resets it (no seed: its generator goes on), ignores
its action and returns its first observation with reward 0. ``reset(seed=s)`` seeds member
i with s + i (or a list of seeds); ``options={"reset_mask": mask}`` resets some members.
Solver ``device`` and ``dtype`` come from the kwargs (``backend`` is implied: torch).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from sweep.envs import build_parts
from sweep.envs.memory import push
from sweep.envs.pomdp import check_action
from sweep.envs.viscous import (
    ViscousEnvParams,
    VorticityRecorder,
    reward,
    shared_solver,
    violations,
)
from sweep.flow import FlowState, SolverParams, StepOutput
from sweep.flow.batched import BatchedPlateSolver, BatchPulses

log = logging.getLogger(__name__)

_BATCHED: dict[tuple[SolverParams, str, str], BatchedPlateSolver] = {}


def shared_batched_solver(params: SolverParams, device: str, dtype: str) -> BatchedPlateSolver:
    """The process-wide batched solver for (params, device, dtype)."""
    key = (params, str(device), dtype)
    if key not in _BATCHED:
        _BATCHED[key] = BatchedPlateSolver(shared_solver(params)[0], device, dtype)
    return _BATCHED[key]


class ViscousBatch:
    """B members of the viscous POMDP (module docstring) with the ``disturbance`` and
    observation set ``obs_set`` objects of ``ViscousEnv``; ``reset`` before ``step``."""

    HISTORY = ("t", "c_L", "c_D", "c_M", "alpha", "alpha_dot")

    def __init__(self, num_envs: int, params: ViscousEnvParams, disturbance, obs_set) -> None:
        self.params = p = params
        self.num_envs = b = int(num_envs)
        sp = p.solver_params()
        self.disturbance = disturbance
        self.obs_set = obs_set
        self.substeps = p.substeps
        self.steady: FlowState = shared_solver(sp)[1]
        self.solver = shared_batched_solver(sp, p.device, p.dtype)
        self.state = self.solver.states([self.steady] * b)
        self.pulses: list[tuple] = [()] * b
        self._pulses = BatchPulses(self.pulses)
        self.k = np.zeros(b, dtype=np.int64)
        self.prev_alpha_ddot = np.zeros(b)
        self.last: list[StepOutput | None] = [None] * b  # each member's last solver output
        self.recorders = (
            [VorticityRecorder(self.solver.plate, p.vorticity_times, p.tau, p.n_steps)
             for _ in range(b)]
            if p.record_vorticity
            else None
        )  # fmt: skip

    def reset(
        self, members: Sequence[int], rngs: Sequence[np.random.Generator]
    ) -> tuple[np.ndarray, list[dict[str, Any]]]:
        """Start new episodes of ``members`` (pulses drawn from ``rngs``); their first
        observations (zero: the α = 0 steady flow has no lift) and reset infos."""
        members = list(members)
        for b, rng in zip(members, rngs, strict=True):
            self.pulses[b] = self.disturbance.sample(rng)
        self._pulses = BatchPulses(self.pulses)
        self.state = self.solver.reset_members(self.state, members, self.steady)
        self.k[members] = 0
        self.prev_alpha_ddot[members] = 0.0
        infos = []
        for b in members:
            self.last[b] = None
            if self.recorders is not None:
                self.recorders[b].clear()
                self.recorders[b].maybe(0, self.steady)
            infos.append({"t": 0.0, "pulses": len(self.pulses[b])})
        return np.zeros((len(members), self.obs_set.size), dtype=np.float32), infos

    def step(self, actions, active: np.ndarray | None = None):
        """One agent step of the ``active`` members (default: all; the others keep their
        state). Returns (obs (B, d) float32, rewards (B,), terminated, truncated, infos: a
        list of B dicts, None for inactive members)."""
        p, b, solver = self.params, self.num_envs, self.solver
        active = np.ones(b, dtype=bool) if active is None else np.asarray(active, dtype=bool)
        alpha_ddot = check_action(actions, b) * p.alpha_ddot_max
        start = self.state
        state, subs = start, []
        for _ in range(self.substeps):
            state, out = solver.step(state, alpha_ddot, self._pulses)
            cols = [out.t, out.c_L, out.c_D, out.c_M, out.alpha, out.alpha_dot, out.cfl]
            subs.append(torch.cat([torch.stack(cols, dim=1), out.traction], dim=1))
        if not active.all():
            state = solver.merge(state, start, ~active)
        self.state = state
        host = torch.stack(subs).cpu().numpy()  # (substeps, B, 7 + 2n): loads, traction
        failed = state.failed.cpu().numpy() & active
        t_now, a_now, ad_now = (x.cpu().numpy() for x in (state.t, state.alpha, state.alpha_dot))
        causes = solver.failures(state) if failed.any() else {}
        obs = np.zeros((b, self.obs_set.size), dtype=np.float32)
        rew = np.zeros(b)
        term = np.zeros(b, dtype=bool)
        trunc = np.zeros(b, dtype=bool)
        infos: list[dict[str, Any] | None] = [None] * b
        for i in np.flatnonzero(active):
            infos[i], rew[i], term[i], trunc[i] = self._member_step(
                i, host[:, i], bool(failed[i]), causes.get(int(i)), alpha_ddot[i],
                float(t_now[i]), float(a_now[i]), float(ad_now[i]), obs[i],
            )  # fmt: skip
        return obs, rew, term, trunc, infos

    def _member_step(self, i, sub, diverged, cause, alpha_ddot, t, alpha, alpha_dot, obs):
        """ViscousEnv.step's bookkeeping for member i (``sub``: its solver steps' outputs)."""
        p = self.params
        self.k[i] += 1
        done = sub[np.isfinite(sub[:, 1])]
        if done.shape[0]:
            t1, cl1, cd1, cm1, a1, ad1, cfl1 = (float(v) for v in done[-1, :7])
            solver = self.solver
            self.last[i] = StepOutput(
                t1, a1, ad1, cl1, cd1, cm1, solver.xhat_np, done[-1, 7:].copy(), solver.ds, cfl1
            )
        out = self.last[i]
        c_l = out.c_L if out is not None else 0.0
        broken = violations(alpha, alpha_dot, c_l, p) + (("solver",) if diverged else ())
        terminated = bool(broken)
        r = reward(c_l, alpha_ddot - self.prev_alpha_ddot[i], terminated, p)
        self.prev_alpha_ddot[i] = alpha_ddot
        truncated = bool(self.k[i] >= p.n_steps and not terminated)
        obs[0], obs[1] = alpha, alpha_dot
        if out is not None:
            obs[2] = out.c_L / p.lift_scale
            if self.obs_set.extras:
                obs[3:] = self.obs_set.viscous_values(out)
        power = float(sum(-o[3] * o[5] for o in done) / len(done)) if len(done) else 0.0
        info: dict[str, Any] = {
            "t": t,
            "c_L": c_l,
            "c_D": float(out.c_D) if out is not None else 0.0,
            "c_M": float(out.c_M) if out is not None else 0.0,
            "power": power,
            "alpha": alpha,
            "alpha_dot": alpha_dot,
            "alpha_ddot": float(alpha_ddot),
        }
        if diverged:
            log.warning("%s; ending the episode as a constraint violation", cause)
            info["diverged"] = 1.0
        self._records(i, info, done, diverged, terminated or truncated)
        if terminated:
            log.debug("episode ended at t = %.3f: %s", t, ", ".join(broken))
        return info, r, terminated, truncated

    def _records(self, i: int, info: dict, done: np.ndarray, diverged: bool, ended: bool) -> None:
        """The optional info entries: solver-step history and vorticity snapshots."""
        if self.params.record_history:
            for j, key in enumerate(self.HISTORY):
                h = np.full(self.substeps, np.nan)  # NaN after a blow-up
                h[: done.shape[0]] = done[:, j]
                info["sub_" + key] = h
        if self.recorders is not None:
            rec = self.recorders[i]
            if not diverged and int(self.k[i]) in rec.steps:
                rec.take(self.solver.member(self.state, i))
            if ended:
                info["vorticity"] = rec.record()


class ViscousVectorEnv(VectorEnv):
    """Gymnasium vector env of the viscous POMDP (module docstring)."""

    def __init__(
        self,
        num_envs: int,
        memory: int = 1,
        disturbance: Any = None,
        obs: Any = None,
        fidelity: str = "paper",
        forcing: str | None = None,
        **kwargs: Any,
    ) -> None:
        self.metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}
        kwargs.setdefault("backend", "torch")
        parts = build_parts("viscous", disturbance, obs, fidelity, forcing, **kwargs)
        self.params = ViscousEnvParams(**kwargs)
        self.core = ViscousBatch(num_envs, self.params, *parts)
        self.num_envs = num_envs
        self.memory = int(memory)
        self.frame = self.core.obs_set.size
        self.obs_names = self.core.obs_set.names
        self.single_observation_space = gym.spaces.Box(
            -np.inf, np.inf, (self.frame * self.memory,), np.float32
        )
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._stack = np.zeros((num_envs, self.frame * self.memory), dtype=np.float32)
        self._rngs: list[np.random.Generator | None] = [None] * num_envs
        self._autoreset = np.zeros(num_envs, dtype=bool)

    def reset(self, *, seed: int | Sequence[int | None] | None = None, options=None):
        n = self.num_envs
        seeds = [None] * n if seed is None else seed
        if isinstance(seeds, int | np.integer):
            seeds = [seeds + i for i in range(n)]
        if len(seeds) != n:
            raise ValueError(f"{len(seeds)} seeds for num_envs = {n}")
        mask = np.ones(n, dtype=bool)
        if options is not None and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], dtype=bool)
            if mask.shape != (n,) or not mask.any():
                raise ValueError(
                    "options['reset_mask'] must be a bool array (num_envs,) with a True"
                )
        members = np.flatnonzero(mask)
        _, infos = self._reset_members(members, [seeds[int(i)] for i in members])
        self._autoreset[members] = False
        return self._stack.copy(), self._infos(members, infos)

    def _reset_members(self, members, seeds):
        for i, s in zip(members, seeds, strict=True):
            if s is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(s)
        obs, infos = self.core.reset(members, [self._rngs[i] for i in members])
        rows = np.zeros((len(members), self._stack.shape[1]), dtype=np.float32)
        push(rows, obs)
        self._stack[members] = rows
        return obs, infos

    def step(self, actions):
        n = self.num_envs
        actions = np.asarray(actions, dtype=np.float64).reshape(n)
        again = np.flatnonzero(self._autoreset)
        active = ~self._autoreset
        per: list[dict[str, Any] | None] = [None] * n
        if again.size:
            _, infos = self._reset_members(again, [None] * again.size)
            for i, inf in zip(again, infos, strict=True):
                per[i] = inf
        obs, rew, term, trunc, infos = self.core.step(np.where(active, actions, 0.0), active)
        live = np.flatnonzero(active)
        rows = self._stack[live]
        push(rows, obs[live])
        self._stack[live] = rows
        for i in live:
            per[i] = infos[i]
        self._autoreset = term | trunc
        info: dict[str, Any] = {}
        for i, inf in enumerate(per):
            info = self._add_info(info, inf, i)
        return self._stack.copy(), rew, term, trunc, info

    def _infos(self, members, infos) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for i, inf in zip(members, infos, strict=True):
            out = self._add_info(out, inf, int(i))
        return out
