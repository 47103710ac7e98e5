"""Benchmark of the viscous solver at the paper's grid (one thread, float64).

    python bench/bench_solver.py [--repeats 7] [--steps 200]

Prints the median ms per solver step first (a line ending in ``ms``), then the seconds
per 100-step episode (500 solver steps from the α = 0 steady state, the representative
two-pulse disturbance, α̈ = 0), each the median of ``--repeats`` runs.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import platform  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from sweep.flow import PlateSolver, PulseParams, SolverParams  # noqa: E402

REPRESENTATIVE = tuple(
    PulseParams(-1.0, -0.125, 0.07, 0.07, t0, 0.02, 1.0, 3 * 0.125 / 0.35) for t0 in (0.5, 1.25)
)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--cache-dir", default=None)
    args = ap.parse_args()
    cache = args.cache_dir or os.path.join(tempfile.gettempdir(), "sweep-bench-cache")
    solver = PlateSolver(SolverParams(), cache_dir=cache)
    steady = solver.steady_state()
    state = steady
    for _ in range(20):  # warm up
        state, _ = solver.step(state, 0.5)
    per_step = []
    for _ in range(args.repeats):
        state = steady
        t = time.perf_counter()
        for _ in range(args.steps):
            state, _ = solver.step(state, 0.0)
        per_step.append((time.perf_counter() - t) / args.steps)
    print(
        f"solver step (paper grid {solver.grid.nx}×{solver.grid.ny}, 1 thread, float64): "
        f"{1e3 * np.median(per_step):.2f} ms"
    )
    episodes = []
    for _ in range(max(3, args.repeats // 2)):
        state = steady
        t = time.perf_counter()
        for _ in range(100):
            for _ in range(5):
                state, out = solver.step(state, 0.0, REPRESENTATIVE)
        episodes.append(time.perf_counter() - t)
    print(f"episode (100 agent steps = 500 solver steps, two pulses): {np.median(episodes):.2f} s")
    print(
        f"runs: per-step ms {np.round(1e3 * np.array(per_step), 2).tolist()}, "
        f"episode s {np.round(episodes, 2).tolist()}"
    )
    print(
        f"machine: {platform.machine()} {platform.processor() or ''} "
        f"{os.cpu_count()} cpus, numpy {np.__version__}, python {platform.python_version()}"
    )


if __name__ == "__main__":
    main()
