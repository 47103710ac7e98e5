"""Benchmark of the viscous solver at the paper's grid (one thread, float64).

    python bench/bench_solver.py [--chunks 21] [--chunk-steps 50]

Prints the median ms per solver step first (a line ending in ``ms``; median over chunks of
``--chunk-steps`` steps, robust to a shared machine), then the seconds per 100-step
episode (500 solver steps from the α = 0 steady state with the representative two-pulse
disturbance, α̈ = 0), then the same per-step figure for the pure-numpy path (numba's fused
advection off), the fastest chunk, and the machine.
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
from sweep.flow.advection import Advection  # noqa: E402
from sweep.flow.jit import HAVE_NUMBA  # noqa: E402

REPRESENTATIVE = tuple(
    PulseParams(-1.0, -0.125, 0.07, 0.07, t0, 0.02, 1.0, 3 * 0.125 / 0.35) for t0 in (0.5, 1.25)
)


def per_step_times(solver: PlateSolver, start, chunks: int, steps: int) -> np.ndarray:
    state = start
    for _ in range(20):  # warm up
        state, _ = solver.step(state, 0.5)
    out = []
    for _ in range(chunks):
        state = start
        t = time.perf_counter()
        for _ in range(steps):
            state, _ = solver.step(state, 0.0)
        out.append((time.perf_counter() - t) / steps)
    return np.array(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--chunks", type=int, default=21)
    ap.add_argument("--chunk-steps", type=int, default=50)
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--cache-dir", default=None)
    args = ap.parse_args()
    cache = args.cache_dir or os.path.join(tempfile.gettempdir(), "sweep-bench-cache")
    solver = PlateSolver(SolverParams(), cache_dir=cache)
    steady = solver.steady_state()
    fast = per_step_times(solver, steady, args.chunks, args.chunk_steps)
    g = solver.grid
    print(
        f"solver step (paper grid {g.nx}×{g.ny}, 1 thread, float64, numba={HAVE_NUMBA}): "
        f"{1e3 * np.median(fast):.2f} ms"
    )
    episodes = []
    for _ in range(args.episodes):
        state = steady
        t = time.perf_counter()
        for _ in range(100):
            for _ in range(5):
                state, _ = solver.step(state, 0.0, REPRESENTATIVE)
        episodes.append(time.perf_counter() - t)
    print(f"episode (100 agent steps = 500 solver steps, two pulses): {np.median(episodes):.2f} s")
    solver.advection = Advection(g, use_jit=False)
    slow = per_step_times(solver, steady, args.chunks, args.chunk_steps)
    print(f"numpy-only path (no numba): {1e3 * np.median(slow):.2f} ms per step")
    print(f"fastest chunk: {1e3 * fast.min():.2f} ms (numba), {1e3 * slow.min():.2f} ms (numpy)")
    print(
        f"machine: {platform.machine()} {os.cpu_count()} cpus, numpy {np.__version__}, "
        f"python {platform.python_version()}, load {os.getloadavg()[0]:.1f}"
    )


if __name__ == "__main__":
    main()
