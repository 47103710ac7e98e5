"""Viscous flow solver: a flat plate pitching about its midchord at Re = 200 (docs/model.md §3).

Vorticity-form immersed-boundary projection (Taira & Colonius; Liska & Colonius) on an
unbounded lattice, in the body-fixed frame: nodal vorticity ω, free-space streamfunction
ψ = −Δx²(G ∗ ω) by the lattice Green's function (``lgf``, ``poisson``), exact integrating
factor for the viscous term (``integrating_factor``), the 2nd-order IF-HERK integrator
(``ifherk``), Roma/Yang DDFs (``ddf``) and 48 plate points (``plate``), the Schur complement
of the no-slip constraint planned once (``operators``), body-frame advection
(``advection``), pulsed point forcing (``forcing``), loads (``loads``), disk cache
(``cache``). numpy/scipy only (torch in ``batched``, ``batched_kernels``). Units:
U = c = ρ = 1; α positive nose-up (clockwise), lift positive up, free stream (1, 0) in the
wind tunnel.

API for the environment
-----------------------
``SolverParams(re=200, dx=0.015, dt=0.006, xlim=(-1.25, 1.5), ylim=(-0.5, 0.5),
n_plate=None (→ 48), ds_ratio=1.4, ddf="roma", if_taps=13, dtype="float64",
steady_t_end=5.0, cfl_max=√3)`` — frozen; ``.key()`` is a stable hash of every parameter.
The node box is 185 × 69 nodes spanning [−1.26, 1.5] × [−0.51, 0.51] (origin on a node,
symmetric in ŷ); the LGF convolution runs on a 375 × 140 FFT grid.

``PulseParams(x0, y0, sigma_x, sigma_y, t0, sigma_t, amp_x, amp_y,
normalisation="authors_code" | "paper_text")`` — one pulse, wind-tunnel coordinates with
origin at the pivot (see ``forcing``); ``.impulse()`` gives its analytic total impulse.
Pulses are skipped when |t − t0| > 4σ_t.

``solver = PlateSolver(params=None, cache_dir=None, cache=True)`` — build once per process
(operators are cached in ``$SWEEP_CACHE`` or ``~/.cache/sweep/flow``).

- ``solver.steady_state() -> FlowState``: α = 0 flow after a 5-convective-time impulsive
  start (cached on disk), clock reset to t = 0. Immutable (read-only arrays): reuse it to
  reset any number of episodes.
- ``solver.initial_state(alpha=0.0, alpha_dot=0.0, t=0.0) -> FlowState``: ω = 0
  (impulsive start).
- ``solver.step(state, alpha_ddot, pulses=()) -> (FlowState, StepOutput)``: one solver
  step Δt with constant α̈ (α, α̇ exact at every stage time); never mutates ``state``.
- ``solver.run(state, n_steps, alpha_ddot=0.0, pulses=()) -> (FlowState, [StepOutput])``.
- ``solver.vorticity(state, frame="body") -> (x, y, omega)``: a copy of ω indexed [i, j]
  (counter-clockwise positive) with 1-D body-frame node coordinates, or 2-D wind-tunnel
  coordinates for ``frame="wind_tunnel"``.
- ``solver.grid`` (``Grid``: dx, nx, ny, x, y), ``solver.xhat``, ``solver.cfl_limit``,
  ``solver.kinematic_cfl(alpha, alpha_dot)``.

``FlowState(t, alpha, alpha_dot, omega, psi)`` (frozen; ``with_time(t)`` re-clocks it).

``StepOutput`` (frozen): ``t, alpha, alpha_dot`` (end of step), ``c_L, c_D`` (wind-tunnel
axes), ``c_M`` (about the midchord, nose-up positive), ``xhat`` (the 48 points, −0.5
leading edge … +0.5 trailing edge), ``traction`` (force per length on the fluid, body
axes), ``pressure`` (raw Δp = p_lower − p_upper at ``xhat``), ``cfl``, and
``pressure_at(x, smooth=True)``: Δp at arbitrary x̂ by linear interpolation of the
¼–½–¼-smoothed point values (the env should use the default, smoothed; ``smooth=False``
uses the raw traction).

``SolverDiverged(RuntimeError)`` with ``.t`` and ``.cause``: raised when the CFL number
passes the integrator's limit (|α̇| well beyond 1.8) or the solution becomes non-finite.

Batched (torch, imported only from ``sweep.flow.batched``)
--------------------------------------------------------
``bs = BatchedPlateSolver(solver, device="cpu", dtype="float64")``: B flows per call with
``solver``'s operators. ``bs.states([FlowState, …])`` / ``bs.steady_states(B)`` →
``BatchState``; ``bs.step(batch, alpha_ddot (B,), pulses=[[PulseParams, …] per member])``
→ ``(BatchState, BatchOutput)`` (c_L, c_D, c_M, traction, … as tensors (B,), NaN for a
failed member); ``bs.failures(batch)`` → {member: SolverDiverged}; ``bs.pressure_at(out,
x)``, ``bs.member(batch, b)`` → ``FlowState``, ``bs.vorticity(batch, b, frame)``,
``bs.reset_members(batch, members, flow)``.

CLI: ``python -m sweep.flow --alpha DEG --t-end T --out FILE.csv`` (see ``__main__``;
``--backend numpy|torch --batch B`` for B staggered copies).
"""

from .forcing import NORMALISATIONS, PulseForcing, PulseParams
from .grid import Grid
from .params import SolverParams
from .solver import FlowState, PlateSolver, SolverDiverged, StepOutput

__all__ = [
    "NORMALISATIONS",
    "FlowState",
    "Grid",
    "PlateSolver",
    "PulseForcing",
    "PulseParams",
    "SolverDiverged",
    "SolverParams",
    "StepOutput",
]
