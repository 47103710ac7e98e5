"""The pitching flat plate in the body frame: state, one solver step, outputs.

``PlateSolver`` advances dω/dt = νL_hω + N(ω) + curl f_pulse + B₁f subject to the no-slip
constraint E C ψ = u′_s − U′_∞ at the plate points, with ψ the free-space streamfunction,
U′_∞ = (cos α, sin α) the free stream in body axes and u′_s = (0, −α̇ x̂) the plate
velocity (pivot at the midchord), by one IF-HERK step per call (``ifherk.py``). α and α̇
are evaluated at every stage time from the step's constant α̈ (``plate.advance``).
The state is immutable: a step returns a new ``FlowState`` and never writes into the old
one, so a cached steady state can reset any number of episodes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from . import loads
from .advection import Advection
from .cache import default_cache_dir, load_or_build
from .forcing import PulseForcing, PulseParams
from .ifherk import ifherk_step, stability_limit
from .operators import FlowOperators
from .params import SolverParams
from .plate import advance

#: the pointwise CFL number of the full velocity may pass the linear limit briefly and
#: locally (the extreme episode's dipoles reach 1.45×); beyond this factor it is a blow-up
RUNAWAY = 2.0


def kinematic_cause(kin: float, alpha_dot: float, limit: float) -> str:
    """Message of a blow-up by the free stream and the frame rotation alone."""
    return (
        f"CFL number {kin:.3g} of the free stream and the pitch rate α̇ = {alpha_dot:.3g} "
        f"at the box corners beyond the integrator's limit {limit:.3g}"
    )


def runaway_cause(cfl: float, limit: float) -> str:
    """Message of a blow-up by the flow velocity (cfl: the CFL number, already times Δt)."""
    return (
        f"CFL number {cfl:.3g} of the flow velocity beyond {RUNAWAY:g}× the "
        f"integrator's limit {limit:.3g} (the solution is running away)"
    )


TRACTION_CAUSE = "non-finite surface traction (the solution blew up)"
LOADS_CAUSE = "non-finite loads"


class SolverDiverged(RuntimeError):
    """The solution became non-finite or the CFL number passed the integrator's limit."""

    def __init__(self, t: float, cause: str):
        super().__init__(f"viscous solver diverged at t = {t:.6g}: {cause}")
        self.t = t
        self.cause = cause


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class FlowState:
    """Time t, pitch angle α (rad, nose-up +), rate α̇ and the nodal fields ω, ψ (read-only,
    body frame, shape (nx, ny) indexed [i, j])."""

    t: float
    alpha: float
    alpha_dot: float
    omega: np.ndarray = field(repr=False)
    psi: np.ndarray = field(repr=False)

    def with_time(self, t: float) -> FlowState:
        """The same flow with its clock set to t (the arrays are shared, not copied)."""
        return replace(self, t=float(t))


@dataclass(frozen=True, eq=False)
class StepOutput:
    """Loads at the end of a step (time t). c_L, c_D in wind-tunnel axes, c_M about the
    midchord (nose-up +). traction: (f_x̂, f_ŷ) on the fluid at the points; xhat: the
    points' body abscissae (−0.5 leading edge … 0.5 trailing edge); pressure: raw
    Δp = p_lower − p_upper at the points."""

    t: float
    alpha: float
    alpha_dot: float
    c_L: float
    c_D: float
    c_M: float
    xhat: np.ndarray = field(repr=False)
    traction: np.ndarray = field(repr=False)
    ds: float = 0.0
    cfl: float = 0.0

    @property
    def pressure(self) -> np.ndarray:
        return loads.pressure_jump(self.traction)

    def pressure_at(self, x: Sequence[float] | np.ndarray, smooth: bool = True) -> np.ndarray:
        """Δp at body abscissae x by linear interpolation of the point values, smoothed by
        the ¼–½–¼ filter unless ``smooth=False`` (then the raw traction is used)."""
        dp = self.pressure
        if smooth:
            dp = loads.smooth_pressure(dp)
        return loads.interpolate(self.xhat, dp, np.asarray(x, dtype=float))


class PlateSolver:
    """Planned body-frame solver for ``params``; build once per process (one per thread:
    ``step`` keeps the current step's kinematics on the object).

    ``cache_dir``: where operators and the steady state are cached (default
    ``$SWEEP_CACHE`` or ``~/.cache/sweep/flow``); ``cache=False`` disables the cache.
    """

    def __init__(
        self,
        params: SolverParams | None = None,
        cache_dir: Path | str | None = None,
        cache: bool = True,
    ):
        self.params = p = params or SolverParams()
        self.cache_dir = (Path(cache_dir) if cache_dir else default_cache_dir()) if cache else None
        self.ops = FlowOperators(p, self.cache_dir)
        self.grid = self.ops.grid
        self.dtype = p.np_dtype
        self.advection = Advection(self.grid, self.dtype)
        self.forcing = PulseForcing(self.grid, self.dtype)
        self.xhat = _frozen(self.ops.xhat.copy())
        self.ds = self.ops.ds
        n = self.ops.n
        self._r2 = np.empty(2 * n)
        self._work = np.empty(self.grid.shape, self.dtype)
        self._win = self.ops.window.slices
        self._wshape = (self.ops.window.ni, self.ops.window.nj)
        self.cfl_limit = p.cfl_max or stability_limit(p.nu * p.dt / p.dx**2)
        g = self.grid
        self._corners = [(x, y) for x in (g.x[0], g.x[-1]) for y in (g.y[0], g.y[-1])]
        self._ctx: tuple[float, float, float, float, Sequence[PulseParams]] = (0, 0, 0, 0, ())
        self._steady: FlowState | None = None

    # ----------------------------------------------------------------- states
    def initial_state(
        self, alpha: float = 0.0, alpha_dot: float = 0.0, t: float = 0.0
    ) -> FlowState:
        """Fluid at rest relative to the wind tunnel's free stream switched on at t
        (impulsive start): ω = 0."""
        z = np.zeros(self.grid.shape, self.dtype)
        return FlowState(float(t), float(alpha), float(alpha_dot), _frozen(z), _frozen(z.copy()))

    def run(
        self,
        state: FlowState,
        n_steps: int,
        alpha_ddot: float = 0.0,
        pulses: Sequence[PulseParams] = (),
    ) -> tuple[FlowState, list[StepOutput]]:
        """Advance ``n_steps`` steps; return (state, list of StepOutput)."""
        outs = []
        for _ in range(n_steps):
            state, out = self.step(state, alpha_ddot, pulses)
            outs.append(out)
        return state, outs

    def steady_state(self) -> FlowState:
        """The α = 0 flow after an impulsive start of ``steady_t_end`` convective times,
        cached on disk (and in memory: every call returns the same immutable state); its
        clock is reset to t = 0."""
        if self._steady is not None:
            return self._steady
        n_steps = math.ceil(self.params.steady_t_end / self.params.dt - 1e-9)

        def build() -> dict[str, np.ndarray]:
            state, _ = self.run(self.initial_state(), n_steps)
            return {"omega": np.array(state.omega), "psi": np.array(state.psi)}

        arrays, _ = load_or_build(self.cache_dir, "steady", self.params.key(), build)
        omega = np.array(arrays["omega"], dtype=self.dtype)
        psi = np.array(arrays["psi"], dtype=self.dtype)
        self._steady = FlowState(0.0, 0.0, 0.0, _frozen(omega), _frozen(psi))
        return self._steady

    # ------------------------------------------------------------------ step
    def step(
        self, state: FlowState, alpha_ddot: float, pulses: Sequence[PulseParams] = ()
    ) -> tuple[FlowState, StepOutput]:
        """Advance one solver step Δt with constant α̈ (and the given force pulses)."""
        h = self.params.dt
        self._ctx = (state.t, state.alpha, state.alpha_dot, float(alpha_ddot), pulses)
        omega, psi, z, cfl = ifherk_step(self, state.omega, state.psi, state.t, h, self._work)
        t1 = state.t + h
        a1, ad1 = advance(state.alpha, state.alpha_dot, alpha_ddot, h)
        kin = max(self.kinematic_cfl(state.alpha, state.alpha_dot), self.kinematic_cfl(a1, ad1))
        if kin > self.cfl_limit:
            raise SolverDiverged(state.t, kinematic_cause(kin, ad1, self.cfl_limit))
        if cfl * h > RUNAWAY * self.cfl_limit:
            raise SolverDiverged(state.t, runaway_cause(cfl * h, self.cfl_limit))
        if not np.all(np.isfinite(z)):
            raise SolverDiverged(t1, TRACTION_CAUSE)
        z = _frozen(z)
        c_l, c_d, c_m = loads.force_coefficients(z, self.xhat, self.ds, a1)
        if not math.isfinite(c_l + c_d + c_m):
            raise SolverDiverged(t1, LOADS_CAUSE)
        new = FlowState(t1, a1, ad1, _frozen(omega), _frozen(psi))
        out = StepOutput(t1, a1, ad1, c_l, c_d, c_m, self.xhat, z, self.ds, cfl * h)
        return new, out

    def kinematic_cfl(self, alpha: float, alpha_dot: float) -> float:
        """max over the box corners of (|cos α − α̇ŷ| + |sin α + α̇x̂|)Δt/Δx: the CFL number
        of the free stream and the frame rotation alone (exact: it is largest at a corner)."""
        ca, sa = math.cos(alpha), math.sin(alpha)
        worst = max(abs(ca - alpha_dot * y) + abs(sa + alpha_dot * x) for x, y in self._corners)
        return worst * self.params.dt / self.params.dx

    def vorticity(
        self, state: FlowState, frame: str = "body"
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, y, ω): the vorticity (a copy, indexed [i, j], counter-clockwise positive) and
        its node coordinates. ``frame="body"``: 1-D x̂, ŷ (the plate on ŷ = 0);
        ``frame="wind_tunnel"``: 2-D arrays x = x̂ cos α + ŷ sin α, y = −x̂ sin α + ŷ cos α
        (origin at the pivot; the scalar ω is the same in both frames)."""
        x, y = self.grid.x, self.grid.y
        if frame == "wind_tunnel":
            xx, yy = self.grid.node_coordinates()
            ca, sa = math.cos(state.alpha), math.sin(state.alpha)
            x, y = xx * ca + yy * sa, -xx * sa + yy * ca
        elif frame != "body":
            raise ValueError(f"frame must be 'body' or 'wind_tunnel', got {frame!r}")
        return x, y, np.array(state.omega)

    # --------------------------------------------- ConstrainedSystem roles
    def _kinematics(self, t: float) -> tuple[float, float]:
        t0, a0, ad0, add, _ = self._ctx
        return advance(a0, ad0, add, t - t0)

    def explicit(
        self, omega: np.ndarray, psi: np.ndarray, t: float, out: np.ndarray, want_cfl: bool
    ) -> float:
        alpha, alpha_dot = self._kinematics(t)
        cfl = self.advection(omega, psi, alpha, alpha_dot, out, want_cfl)
        pulses = self._ctx[4]
        if pulses:
            self.forcing.vorticity_source(pulses, t, alpha, out)
        return cfl

    def half_step(self, x: np.ndarray) -> np.ndarray:
        return self.ops.half(x)

    def project(
        self, ystar: np.ndarray, t: float, kind: str
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        alpha, alpha_dot = self._kinematics(t)
        ystar[0, :] = 0.0
        ystar[-1, :] = 0.0
        ystar[:, 0] = 0.0
        ystar[:, -1] = 0.0
        psi = self.ops.poisson(ystar)
        n = self.ops.n
        r2 = self._r2
        r2[:n] = -math.cos(alpha)
        r2[n:] = -alpha_dot * self.xhat - math.sin(alpha)
        r2 -= self.ops.surface.point_velocity(psi)
        g = self.ops.s_inv[kind] @ r2
        corr = (self.ops.m[kind] @ g).reshape(self._wshape)
        ystar[self._win] += corr
        psi += self.ops.poisson_window(corr)
        return ystar, psi, g

    def add_force(self, x: np.ndarray, g: np.ndarray, kind: str, scale: float) -> None:
        x[self._win] += (scale * (self.ops.m[kind] @ g)).reshape(self._wshape)
