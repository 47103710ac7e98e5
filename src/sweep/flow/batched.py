"""B independent pitching plates advanced together by one IF-HERK step per call (torch).

``BatchedPlateSolver`` runs exactly the scheme of :class:`~sweep.flow.PlateSolver` (same
grid, LGF, integrating factor, DDF, Schur complements S_H, S₀ and loads, taken from its
cached ``FlowOperators``) on fields of shape (B, nx, ny): member b obeys

    dω_b/dt = νL_hω_b + N(ω_b; α_b, α̇_b) + curl f_b(t) + B₁z_b,
    E C ψ_b = (0, −α̇_b x̂) − (cos α_b, sin α_b),

with its own time t_b, pitch α_b, α̇_b, constant α̈_b over the step and its own force pulses
f_b. Only the state differs between members; the operators are shared. Linear algebra
differs from the scalar solver only in how it is grouped: from B = 8 on, the constraint
correction's streamfunction Ψ(M_kind g) is the product of g with the planned fields
Ψ(M_kind) (one GEMM for the batch instead of a windowed FFT convolution per member), and
E C ψ reads ψ on the support of E C only. Members agree with ``PlateSolver`` to round-off
(≈ 1e−13 in float64).

Health, per member and without a host round trip: the checks of ``PlateSolver.step`` in
its order (kinematic CFL at the box corners, runaway CFL of the flow, non-finite traction,
non-finite loads) are evaluated as tensors; a member that fails one is frozen (its state
stays that of the start of the failing step, its outputs are NaN) while the others go on,
and ``failures(state)`` gives each failed member's :class:`SolverDiverged` with the same
time and message as the scalar solver. Time and kinematics are float64 on the device; a
host copy of every member's clock (exact: t advances by Δt) selects the active pulses.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import torch

from . import loads
from .batched_kernels import (
    KERNELS,
    AdvectionT,
    BatchPulses,
    HeatT,
    LGFConvolutionT,
    PulseSourceT,
    default_kernels,
)
from .forcing import PulseParams
from .ifherk import A11, A21, A22, A31, A32, A33, C_TILDE
from .params import SolverParams
from .solver import (
    LOADS_CAUSE,
    RUNAWAY,
    TRACTION_CAUSE,
    FlowState,
    PlateSolver,
    SolverDiverged,
    kinematic_cause,
    runaway_cause,
)

DTYPES = {"float64": torch.float64, "float32": torch.float32}
#: from this batch size on, Ψ(M g) is the product g·Ψ(M) (below: the windowed FFT solve)
GEMM_BATCH = 8
#: failure codes of ``BatchState.fail_code`` (0: healthy), in the order of the checks
KINEMATIC, RUNAWAY_FLOW, TRACTION, LOADS = 1, 2, 3, 4


@dataclass(frozen=True, eq=False)
class BatchState:
    """B flows: clock (host float64, the exact times), t, α, α̇ (device float64), ω, ψ
    (B, nx, ny) and the health record (failed, fail_code, fail_t, fail_value)."""

    clock: np.ndarray
    t: torch.Tensor
    alpha: torch.Tensor
    alpha_dot: torch.Tensor
    omega: torch.Tensor = field(repr=False)
    psi: torch.Tensor = field(repr=False)
    failed: torch.Tensor = field(repr=False)
    fail_code: torch.Tensor = field(repr=False)
    fail_t: torch.Tensor = field(repr=False)
    fail_value: torch.Tensor = field(repr=False)

    @property
    def size(self) -> int:
        return int(self.clock.size)


_MEMBER_FIELDS = (
    "t", "alpha", "alpha_dot", "omega", "psi", "failed", "fail_code", "fail_t", "fail_value"
)  # fmt: skip


@dataclass(frozen=True, eq=False)
class BatchOutput:
    """Loads of each member at the end of a step (as ``StepOutput``; NaN for a failed
    member): t, α, α̇, c_L, c_D, c_M, cfl (B,), traction (B, 2n) on the fluid, body axes."""

    t: torch.Tensor
    alpha: torch.Tensor
    alpha_dot: torch.Tensor
    c_L: torch.Tensor
    c_D: torch.Tensor
    c_M: torch.Tensor
    traction: torch.Tensor = field(repr=False)
    cfl: torch.Tensor = field(repr=False)

    @property
    def pressure(self) -> torch.Tensor:
        """Raw Δp = p_lower − p_upper = −f_ŷ at the plate points, (B, n)."""
        return -self.traction[:, self.traction.shape[1] // 2 :]


class BatchedPlateSolver:
    """Batched twin of ``PlateSolver`` built from its cached operators.

    ``solver``: a ``PlateSolver`` (or its ``SolverParams``; None: the paper's). ``device``,
    ``dtype`` (``"float64"`` | ``"float32"``): where and in which precision the fields live.
    ``kernels``: ``"torch"`` | ``"scipy"`` (module ``batched_kernels``; default by device).
    """

    def __init__(
        self,
        solver: PlateSolver | SolverParams | None = None,
        device: str | torch.device = "cpu",
        dtype: str = "float64",
        kernels: str | None = None,
    ):
        if not isinstance(solver, PlateSolver):
            solver = PlateSolver(solver)
        if dtype not in DTYPES:
            raise ValueError(f"dtype must be one of {sorted(DTYPES)}, got {dtype!r}")
        self.plate = solver
        self.params = p = solver.params
        self.device = dev = torch.device(device)
        self.dtype = dt = DTYPES[dtype]
        self.kernels = kernels or default_kernels(dev)
        if self.kernels not in KERNELS or (self.kernels == "scipy" and dev.type != "cpu"):
            raise ValueError(f"kernels must be one of {KERNELS} ('scipy' on the CPU only)")
        ops = solver.ops
        self.grid = g = solver.grid
        self.h = p.dt
        self.cfl_limit = solver.cfl_limit
        self.n = ops.n
        self.ds = ops.ds
        self.xhat_np = np.array(solver.xhat, dtype=np.float64)
        self.xhat = torch.as_tensor(self.xhat_np, device=dev)
        self.poisson = LGFConvolutionT(ops.poisson, dt, dev, self.kernels)
        self.heat = HeatT(ops.half.taps, dt, dev, self.kernels)
        self.advection = AdvectionT(g, dt, dev, self.kernels)
        self.forcing = PulseSourceT(g, dt, dev)
        self.win = ops.window.slices
        self.wshape = (ops.window.ni, ops.window.nj)
        self.poisson_window = LGFConvolutionT(ops.poisson_window, dt, dev, self.kernels)
        self.m: dict[str, torch.Tensor] = {}
        self.s_inv: dict[str, torch.Tensor] = {}
        self._psi_m: dict[str, torch.Tensor] = {}
        for kind in ("H", "0"):
            m = np.asarray(ops.m[kind], dtype=np.float64)
            self.m[kind] = torch.as_tensor(m.T.copy(), device=dev).to(dt)  # (2n, |W|)
            self.s_inv[kind] = torch.as_tensor(ops.s_inv[kind].T.copy(), device=dev).to(dt)
        ec = ops.surface.ec.tocsc()
        cols = np.flatnonzero(np.diff(ec.indptr))
        self.ec_cols = torch.as_tensor(cols, device=dev)
        self.ec_t = torch.as_tensor(ec[:, cols].toarray().T.copy(), device=dev).to(dt)
        cx = np.array([g.x[0], g.x[0], g.x[-1], g.x[-1]])
        cy = np.array([g.y[0], g.y[-1], g.y[0], g.y[-1]])
        self.corner_x = torch.as_tensor(cx, device=dev)
        self.corner_y = torch.as_tensor(cy, device=dev)

    def psi_m(self, kind: str) -> torch.Tensor:
        """Ψ(M_kind): the streamfunctions of the 2n force fields, (2n, nx·ny), planned on
        first use (2n windowed solves)."""
        if kind not in self._psi_m:
            ops = self.plate.ops
            m = np.asarray(ops.m[kind], dtype=np.float64)
            fields = [ops.poisson_window(m[:, k].reshape(self.wshape)) for k in range(2 * self.n)]
            psi_m = np.stack(fields).reshape(2 * self.n, -1)
            self._psi_m[kind] = torch.as_tensor(psi_m, device=self.device).to(self.dtype)
        return self._psi_m[kind]

    # ----------------------------------------------------------------- states
    def states(self, flows: Sequence[FlowState]) -> BatchState:
        """The batch of the given scalar states (copied to the device)."""
        dev, f64 = self.device, torch.float64
        b = len(flows)
        omega = torch.as_tensor(np.stack([np.asarray(s.omega) for s in flows]), device=dev)
        psi = torch.as_tensor(np.stack([np.asarray(s.psi) for s in flows]), device=dev)
        return BatchState(
            clock=np.array([float(s.t) for s in flows]),
            t=torch.tensor([float(s.t) for s in flows], dtype=f64, device=dev),
            alpha=torch.tensor([float(s.alpha) for s in flows], dtype=f64, device=dev),
            alpha_dot=torch.tensor([float(s.alpha_dot) for s in flows], dtype=f64, device=dev),
            omega=omega.to(self.dtype),
            psi=psi.to(self.dtype),
            failed=torch.zeros(b, dtype=torch.bool, device=dev),
            fail_code=torch.zeros(b, dtype=torch.int64, device=dev),
            fail_t=torch.full((b,), math.nan, dtype=f64, device=dev),
            fail_value=torch.full((b, 2), math.nan, dtype=f64, device=dev),
        )

    def steady_states(self, b: int) -> BatchState:
        """B copies of the cached α = 0 steady state (``PlateSolver.steady_state``)."""
        return self.states([self.plate.steady_state()] * b)

    def reset_members(
        self, state: BatchState, members: Sequence[int], flow: FlowState
    ) -> BatchState:
        """``state`` with the given members replaced by ``flow`` (health cleared)."""
        if len(members) == 0:
            return state
        idx = torch.as_tensor(np.asarray(members, dtype=np.int64), device=self.device)
        one = self.states([flow])
        new = {}
        for name in (
            "t",
            "alpha",
            "alpha_dot",
            "omega",
            "psi",
            "failed",
            "fail_code",
            "fail_t",
            "fail_value",
        ):
            a = getattr(state, name).clone()
            a[idx] = getattr(one, name)[0]
            new[name] = a
        clock = state.clock.copy()
        clock[np.asarray(members)] = float(flow.t)
        return replace(state, clock=clock, **new)

    def merge(self, new: BatchState, old: BatchState, keep: np.ndarray) -> BatchState:
        """``new`` with the members where ``keep`` (host bool (B,)) is True taken from ``old``."""
        k = torch.as_tensor(np.asarray(keep, dtype=bool), device=self.device)
        fields = {}
        for name in _MEMBER_FIELDS:
            a, b = getattr(new, name), getattr(old, name)
            fields[name] = torch.where(k.reshape(-1, *([1] * (a.ndim - 1))), b, a)
        return replace(new, clock=np.where(keep, old.clock, new.clock), **fields)

    def member(self, state: BatchState, b: int) -> FlowState:
        """Member b as a scalar ``FlowState`` (host copies, the field dtype of the batch)."""
        return FlowState(
            float(state.t[b]),
            float(state.alpha[b]),
            float(state.alpha_dot[b]),
            state.omega[b].cpu().numpy().copy(),
            state.psi[b].cpu().numpy().copy(),
        )

    def failures(self, state: BatchState) -> dict[int, SolverDiverged]:
        """The failed members and their ``SolverDiverged`` (time and cause as ``PlateSolver``
        gives them); reads the health record back to the host."""
        code = state.fail_code.cpu().numpy()
        t = state.fail_t.cpu().numpy()
        v = state.fail_value.cpu().numpy()
        out = {}
        for b in np.flatnonzero(code):
            c = int(code[b])
            if c == KINEMATIC:
                cause = kinematic_cause(float(v[b, 0]), float(v[b, 1]), self.cfl_limit)
            elif c == RUNAWAY_FLOW:
                cause = runaway_cause(float(v[b, 0]), self.cfl_limit)
            else:
                cause = TRACTION_CAUSE if c == TRACTION else LOADS_CAUSE
            out[int(b)] = SolverDiverged(float(t[b]), cause)
        return out

    def vorticity(
        self, state: BatchState, b: int, frame: str = "body"
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, y, ω) of member b, as ``PlateSolver.vorticity``."""
        return self.plate.vorticity(self.member(state, b), frame)

    # ------------------------------------------------------------------ step
    def run(
        self,
        state: BatchState,
        n_steps: int,
        alpha_ddot: float | Sequence[float] | np.ndarray | torch.Tensor = 0.0,
        pulses: BatchPulses | Sequence[Sequence[PulseParams]] | None = None,
    ) -> tuple[BatchState, list[BatchOutput]]:
        """Advance ``n_steps`` steps; return (state, list of BatchOutput)."""
        outs = []
        for _ in range(n_steps):
            state, out = self.step(state, alpha_ddot, pulses)
            outs.append(out)
        return state, outs

    def step(
        self,
        state: BatchState,
        alpha_ddot: float | Sequence[float] | np.ndarray | torch.Tensor,
        pulses: BatchPulses | Sequence[Sequence[PulseParams]] | None = None,
    ) -> tuple[BatchState, BatchOutput]:
        """Advance every healthy member by one step Δt with its constant α̈ (and pulses)."""
        dev, f64, h, b = self.device, torch.float64, self.h, state.size
        add = torch.as_tensor(alpha_ddot, dtype=f64, device=dev).expand(b)
        if pulses is not None and not isinstance(pulses, BatchPulses):
            pulses = BatchPulses(pulses)
        if pulses is not None and len(pulses) != b:
            raise ValueError(f"pulses for {len(pulses)} members, the batch has {b}")
        a0, ad0, clock = state.alpha, state.alpha_dot, state.clock
        stages = {}
        for c in sorted(set(C_TILDE) | {0.0}):
            st = clock + c * h
            tau = torch.as_tensor(st - clock, device=dev)
            stages[c] = (st, a0 + tau * (ad0 + 0.5 * tau * add), ad0 + tau * add)

        def explicit(omega, psi, c, want_cfl=False):
            st, alpha, alpha_dot = stages[c]
            r, cfl = self.advection(omega, psi, alpha, alpha_dot, want_cfl)
            if pulses is not None:
                self.forcing.add(r, pulses, st, alpha)
            return r, cfl

        def project(ystar, c, kind):
            _, alpha, alpha_dot = stages[c]
            ystar[:, 0, :] = 0.0
            ystar[:, -1, :] = 0.0
            ystar[:, :, 0] = 0.0
            ystar[:, :, -1] = 0.0
            psi = self.poisson(ystar)
            r2 = torch.cat(
                [
                    -torch.cos(alpha)[:, None].expand(b, self.n),
                    -alpha_dot[:, None] * self.xhat - torch.sin(alpha)[:, None],
                ],
                dim=1,
            )
            r2 = r2.to(self.dtype) - psi.reshape(b, -1)[:, self.ec_cols] @ self.ec_t
            g = r2 @ self.s_inv[kind]
            corr = (g @ self.m[kind]).reshape(b, *self.wshape)
            ystar[(slice(None), *self.win)] += corr
            if b >= GEMM_BATCH:  # one GEMM for the batch beats b windowed FFT solves
                psi += (g @ self.psi_m(kind)).reshape(psi.shape)
            else:
                psi += self.poisson_window(corr)
            return ystar, psi, g

        def add_force(x, g, kind, scale):
            x[(slice(None), *self.win)] += (scale * (g @ self.m[kind])).reshape(b, *self.wshape)

        # ifherk.ifherk_step, member by member
        r, cfl = explicit(state.omega, state.psi, 0.0, True)
        both = self.heat(torch.cat([state.omega, r]))
        a1, w1 = both[:b], both[b:]
        y2, psi2, g1 = project(torch.add(a1, w1, alpha=h * A11), C_TILDE[0], "H")
        add_force(w1, g1, "H", 1.0 / (h * A11))
        r, _ = explicit(y2, psi2, C_TILDE[0])
        q = torch.add(a1, w1, alpha=h * A21).add_(r, alpha=h * A22)
        p = torch.add(a1, w1, alpha=h * A31).add_(r, alpha=h * A32)
        both = self.heat(torch.cat([q, p]))
        ystar, p = both[:b], both[b:]
        y3, psi3, g2 = project(ystar, C_TILDE[1], "H")
        add_force(p, g2, "H", A32 / A22)
        r, _ = explicit(y3, psi3, C_TILDE[1])
        p.add_(r, alpha=h * A33)
        omega, psi, g3 = project(p, C_TILDE[2], "0")
        z = (g3 / (h * A33)).to(f64)

        t1 = state.t + h
        a1k = a0 + h * (ad0 + 0.5 * h * add)
        ad1 = ad0 + h * add
        kin = torch.maximum(self.kinematic_cfl(a0, ad0), self.kinematic_cfl(a1k, ad1))
        ca, sa = torch.cos(a1k), torch.sin(a1k)
        fxh = -self.ds * z[:, : self.n].sum(dim=1)
        fyh_k = -self.ds * z[:, self.n :]
        fyh = fyh_k.sum(dim=1)
        c_d = 2.0 * (fxh * ca + fyh * sa)
        c_l = 2.0 * (-fxh * sa + fyh * ca)
        c_m = -2.0 * (fyh_k @ self.xhat)
        code = torch.where(
            kin > self.cfl_limit,
            KINEMATIC,
            torch.where(
                cfl * h > RUNAWAY * self.cfl_limit,
                RUNAWAY_FLOW,
                torch.where(
                    ~torch.isfinite(z).all(dim=1),
                    TRACTION,
                    torch.where(~torch.isfinite(c_l + c_d + c_m), LOADS, 0),
                ),
            ),
        )
        new_fail = (code > 0) & ~state.failed
        failed = state.failed | new_fail
        at_start = (code == KINEMATIC) | (code == RUNAWAY_FLOW)
        fail_t = torch.where(new_fail, torch.where(at_start, state.t, t1), state.fail_t)
        value = torch.stack([torch.where(code == KINEMATIC, kin, cfl * h), ad1], dim=1)
        fail_value = torch.where(new_fail[:, None], value, state.fail_value)
        keep = failed.reshape(-1, 1, 1)
        nan = torch.tensor(math.nan, dtype=f64, device=dev)
        new = BatchState(
            clock=clock + h,
            t=torch.where(failed, state.t, t1),
            alpha=torch.where(failed, a0, a1k),
            alpha_dot=torch.where(failed, ad0, ad1),
            omega=torch.where(keep, state.omega, omega),
            psi=torch.where(keep, state.psi, psi),
            failed=failed,
            fail_code=torch.where(new_fail, code, state.fail_code),
            fail_t=fail_t,
            fail_value=fail_value,
        )
        ok = ~failed

        def masked(x):
            return torch.where(ok if x.ndim == 1 else ok[:, None], x, nan)

        out = BatchOutput(
            masked(t1), masked(a1k), masked(ad1), masked(c_l), masked(c_d), masked(c_m),
            masked(z), masked(cfl * h),
        )  # fmt: skip
        return new, out

    def kinematic_cfl(self, alpha: torch.Tensor, alpha_dot: torch.Tensor) -> torch.Tensor:
        """max over the box corners of (|cos α − α̇ŷ| + |sin α + α̇x̂|)Δt/Δx, per member."""
        a, ad = alpha[:, None], alpha_dot[:, None]
        worst = (torch.cos(a) - ad * self.corner_y).abs() + (
            torch.sin(a) + ad * self.corner_x
        ).abs()
        return worst.amax(dim=1) * self.params.dt / self.params.dx

    # ---------------------------------------------------------------- outputs
    def sensor_matrix(self, x: Sequence[float] | np.ndarray, smooth: bool = True) -> torch.Tensor:
        """W (n, len(x)) with Δp(x) = Δp_points @ W: ``StepOutput.pressure_at`` as a matrix
        (linear interpolation of the ¼–½–¼-smoothed point values unless ``smooth=False``)."""
        eye = np.eye(self.n)
        cols = [loads.smooth_pressure(e) if smooth else e for e in eye]
        w = np.stack([loads.interpolate(self.xhat_np, c, np.asarray(x, float)) for c in cols])
        return torch.as_tensor(w.reshape(self.n, -1), device=self.device)

    def pressure_at(self, out: BatchOutput, x, smooth: bool = True) -> torch.Tensor:
        """Δp at body abscissae x for every member, (B, len(x)), float64."""
        return out.pressure @ self.sensor_matrix(x, smooth)
