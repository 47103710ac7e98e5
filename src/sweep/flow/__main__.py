"""Command line: an impulsively started (optionally pitching, forced) plate.

    python -m sweep.flow --alpha 10 --t-end 1 --out cl.csv
    python -m sweep.flow --alpha 0 --t-end 0.3 --alpha-ddot "0:1" --out ramp.csv
    python -m sweep.flow --from-steady --t-end 3 --out pulse.csv \
        --pulse=-1,-0.125,0.07,0.07,0.5,0.02,1,1.0714 --pulse=-1,-0.125,0.07,0.07,1.25,0.02,1,1.0714

writes one row per solver step, columns ``t,c_L,c_D,c_M`` (wind-tunnel axes; c_M about the
midchord, nose-up positive), and optional vorticity snapshots (``.npz`` with x, y, omega).
``--alpha-ddot`` is a piecewise-constant schedule "t0:v0,t1:v1,…" (α̈ = v_k from t_k on;
α̈ = 0 before t0). Write ``--pulse=…`` with "=" (the values start with a minus sign).
The validation runs of the issue: ``--alpha 10 --t-end 0.9`` (paper box), add
``--xlim -2.5 3 --ylim -1 1`` (box 2×) or ``--dx 0.0075 --dt 0.003 --if-taps 15`` (Δx/2).

``--batch B`` runs B copies, copy b with α̈ + b·``--stagger`` (copy 0 is the run above), and
writes the columns ``t,member,c_L,c_D,c_M`` (snapshots ``omega_t<t>_m<b>.npz``);
``--backend torch`` advances them together with ``sweep.flow.batched`` (``--device``,
``--dtype``), ``numpy`` one after the other with ``PlateSolver``. A copy that blows up
is reported on stderr and its rows are NaN from then on (exit status 1). The wall time
per flow-step is printed on stderr.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

from .forcing import NORMALISATIONS, PulseParams
from .params import SolverParams
from .solver import PlateSolver, SolverDiverged


def parse_schedule(text: str | None) -> list[tuple[float, float]]:
    if not text:
        return []
    pairs = []
    for item in text.split(","):
        t, v = item.split(":")
        pairs.append((float(t), float(v)))
    return sorted(pairs)


def schedule_value(schedule: list[tuple[float, float]], t: float) -> float:
    value = 0.0
    for t0, v in schedule:
        if t >= t0 - 1e-12:
            value = v
    return value


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m sweep.flow", description=__doc__.split("\n")[0])
    p.add_argument("--alpha", type=float, default=0.0, help="initial angle of attack, degrees")
    p.add_argument("--t-end", type=float, required=True, help="final time (convective)")
    p.add_argument("--out", type=Path, required=True, help="CSV file to write")
    p.add_argument("--re", type=float, default=200.0)
    p.add_argument("--dx", type=float, default=0.015)
    p.add_argument("--dt", type=float, default=0.006)
    p.add_argument("--xlim", type=float, nargs=2, default=(-1.25, 1.5), metavar=("XMIN", "XMAX"))
    p.add_argument("--ylim", type=float, nargs=2, default=(-0.5, 0.5), metavar=("YMIN", "YMAX"))
    p.add_argument("--n-plate", type=int, default=None, help="plate points (default ≈ 1/1.4Δx)")
    p.add_argument("--ddf", default="roma", choices=["roma", "yang3"])
    p.add_argument("--if-taps", type=int, default=13)
    p.add_argument("--alpha-ddot", default=None, help='schedule "t0:v0,t1:v1,…" (rad/time²)')
    p.add_argument(
        "--pulse",
        action="append",
        default=[],
        help="x0,y0,sigma_x,sigma_y,t0,sigma_t,amp_x,amp_y (repeatable)",
    )
    p.add_argument("--normalisation", default="authors_code", choices=NORMALISATIONS)
    p.add_argument("--from-steady", action="store_true", help="start from the α = 0 steady state")
    p.add_argument("--snapshots", default=None, help="comma-separated times for ω snapshots")
    p.add_argument("--snapshot-dir", type=Path, default=None)
    p.add_argument("--cache-dir", type=Path, default=None)
    p.add_argument("--backend", default="numpy", choices=["numpy", "torch"])
    p.add_argument("--batch", type=int, default=1, help="copies with staggered α̈")
    p.add_argument("--stagger", type=float, default=0.5, help="α̈ offset between copies")
    p.add_argument("--device", default="cpu", help="torch backend: cpu, cuda, …")
    p.add_argument("--dtype", default="float64", choices=["float64", "float32"])
    return p


def run_copies(args, solver, state, pulses, schedule, n_steps, snaps, snap_dir):
    """Rows (t, member, c_L, c_D, c_M) of ``--batch`` copies, the failures by member and the
    wall time of the steps."""
    h, nb = solver.params.dt, args.batch
    rows, failures = [], {}
    if args.backend == "torch":
        import torch  # noqa: PLC0415 (only this backend needs it)

        from .batched import BatchedPlateSolver  # noqa: PLC0415

        torch.set_num_threads(1)
        bs = BatchedPlateSolver(solver, device=args.device, dtype=args.dtype)
        batch = bs.states([state] * nb)
        start = time.perf_counter()
        for _ in range(n_steps):
            add = [schedule_value(schedule, batch.clock[0]) + b * args.stagger for b in range(nb)]
            batch, out = bs.step(batch, add, [pulses] * nb)
            loads = torch.stack([out.t, out.c_L, out.c_D, out.c_M], 1).cpu().numpy()
            rows += [(lo[0], b, *lo[1:]) for b, lo in enumerate(loads)]
            while snaps and batch.clock[0] >= snaps[0] - 0.5 * h:
                for b in range(nb):
                    x, y, omega = bs.vorticity(batch, b)
                    save_snapshot(snap_dir, snaps[0], b, x, y, omega, float(batch.t[b]))
                snaps.pop(0)
        return rows, bs.failures(batch), time.perf_counter() - start
    start = time.perf_counter()
    for b in range(nb):
        s, left = state, list(snaps)
        for _ in range(n_steps):
            try:
                s, out = solver.step(s, schedule_value(schedule, s.t) + b * args.stagger, pulses)
            except SolverDiverged as exc:
                failures[b] = exc
                break
            rows.append((out.t, b, out.c_L, out.c_D, out.c_M))
            while left and s.t >= left[0] - 0.5 * h:
                save_snapshot(snap_dir, left[0], b, *solver.vorticity(s), s.t)
                left.pop(0)
    wall = time.perf_counter() - start
    return sorted(rows, key=lambda r: (round(r[0] / h), r[1])), failures, wall


def write_copies(args, solver, state, pulses, schedule, n_steps, snaps, snap_dir) -> int:
    """``--batch``/``--backend torch``: run the copies, write their rows; exit status."""
    if args.batch < 1:
        raise SystemExit("--batch must be ≥ 1")
    rows, failures, wall = run_copies(
        args, solver, state, pulses, schedule, n_steps, snaps, snap_dir
    )
    with open(args.out, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["t", "member", "c_L", "c_D", "c_M"])
        for t, b, *loads in rows:
            writer.writerow([f"{t:.6f}", b] + [f"{v:.10g}" for v in loads])
    for b, exc in sorted(failures.items()):
        print(f"copy {b}: {exc}", file=sys.stderr)
    per = 1e3 * wall / (n_steps * args.batch)
    print(
        f"wrote {n_steps} steps × {args.batch} copies ({args.backend}) to {args.out}: "
        f"{per:.3f} ms per flow-step",
        file=sys.stderr,
    )
    return 1 if failures else 0


def save_snapshot(snap_dir: Path, t: float, member: int, x, y, omega, t_state: float) -> None:
    snap_dir.mkdir(parents=True, exist_ok=True)
    np.savez(snap_dir / f"omega_t{t:.4f}_m{member}.npz", x=x, y=y, omega=omega, t=t_state)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    params = SolverParams(
        re=args.re,
        dx=args.dx,
        dt=args.dt,
        xlim=tuple(args.xlim),
        ylim=tuple(args.ylim),
        n_plate=args.n_plate,
        ddf=args.ddf,
        if_taps=args.if_taps,
    )
    solver = PlateSolver(params, cache_dir=args.cache_dir)
    pulses = []
    for text in args.pulse:
        vals = [float(v) for v in text.split(",")]
        if len(vals) != 8:
            raise SystemExit(f"--pulse needs 8 comma-separated numbers, got {text!r}")
        x0, y0, sx, sy, t0, st, ax, ay = vals
        pulses.append(PulseParams(x0, y0, sx, sy, t0, st, ax, ay, args.normalisation))
    schedule = parse_schedule(args.alpha_ddot)
    snaps = sorted(float(s) for s in args.snapshots.split(",")) if args.snapshots else []
    snap_dir = args.snapshot_dir or args.out.parent
    if args.from_steady:
        state = solver.steady_state()
        if args.alpha:
            raise SystemExit("--from-steady starts at α = 0; drop --alpha")
    else:
        state = solver.initial_state(alpha=math.radians(args.alpha))
    n_steps = math.ceil(args.t_end / params.dt - 1e-9)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    if args.batch > 1 or args.backend == "torch":
        return write_copies(args, solver, state, pulses, schedule, n_steps, snaps, snap_dir)
    with open(args.out, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["t", "c_L", "c_D", "c_M"])
        for _ in range(n_steps):
            state, out = solver.step(state, schedule_value(schedule, state.t), pulses)
            writer.writerow(
                [f"{out.t:.6f}", f"{out.c_L:.10g}", f"{out.c_D:.10g}", f"{out.c_M:.10g}"]
            )
            while snaps and state.t >= snaps[0] - 0.5 * params.dt:
                x, y, omega = solver.vorticity(state)
                snap_dir.mkdir(parents=True, exist_ok=True)
                np.savez(snap_dir / f"omega_t{snaps[0]:.4f}.npz", x=x, y=y, omega=omega, t=state.t)
                snaps.pop(0)
    print(f"wrote {n_steps} steps to {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
