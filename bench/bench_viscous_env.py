"""Viscous env: seconds per 100-step episode with no control (target ≤ 2.5 s).

    python bench/bench_viscous_env.py [--repeats 3] [--obs pressure] [--disturbance two_pulses]

Times whole episodes through the gymnasium API (memory 4, the memory wrapper included,
episode seeds 0, 1, …) and, in the same run, the bare solver doing the same 500 steps with
the same pulses, so the env's own overhead (observation, pressure sensors, reward, info)
is the difference. Medians over repeats; the first episode (solver build, steady state
from the disk cache) is timed separately.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

from sweep.cell.options import make_env


def episode(env, seed: int) -> tuple[float, int]:
    a = np.zeros(1, dtype=np.float32)
    t0 = time.perf_counter()
    env.reset(seed=seed)
    n = 0
    while True:
        _, _, term, trunc, _ = env.step(a)
        n += 1
        if term or trunc:
            return time.perf_counter() - t0, n


def bare_solver(env, seed: int) -> float:
    base = env.unwrapped
    base.reset(seed=seed)
    solver, pulses = base.solver, base.pulses
    state = solver.steady_state()
    t0 = time.perf_counter()
    for _ in range(base.params.n_steps * base.substeps):
        state, _ = solver.step(state, 0.0, pulses)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--obs", default="pressure")
    ap.add_argument("--disturbance", default="two_pulses")
    args = ap.parse_args()
    t0 = time.perf_counter()
    env = make_env(
        "viscous", memory=4, obs=args.obs, disturbance=args.disturbance, terminate_on_lift=False
    )
    build = time.perf_counter() - t0
    first, _ = episode(env, 0)
    eps, bare = [], []
    for i in range(args.repeats):
        t, n = episode(env, i)
        assert n == 100, f"episode {i} ended after {n} steps"
        eps.append(t)
        bare.append(bare_solver(env, i))
    e, b = statistics.median(eps), statistics.median(bare)
    print(f"env build (solver + cached steady state): {build:.2f} s; first episode {first:.2f} s")
    print(
        f"viscous env, obs={args.obs}, disturbance={args.disturbance}, memory 4, no control: "
        f"{e:.2f} s per 100-step episode (median of {args.repeats}; "
        f"{1e3 * e / 100:.1f} ms per agent step)"
    )
    print(
        f"bare solver, same 500 steps and pulses: {b:.2f} s "
        f"({1e3 * b / 500:.2f} ms per solver step); env overhead {100 * (e - b) / b:+.1f} %"
    )


if __name__ == "__main__":
    main()
