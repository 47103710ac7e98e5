"""Benchmark of the batched viscous solver against ``PlateSolver`` (paper grid, one thread).

    python bench/bench_batched_flow.py [--batches 1 8 32] [--dtypes float64 float32]
        [--device cpu] [--rounds 7] [--kernels scipy|torch]

Per-flow milliseconds per solver step: the wall time of a chunk of steps of the whole batch
divided by (steps × B), from the α = 0 steady state with α̈ = 0 (no pulses, like
``bench_solver.py``). The machine is shared, so every round measures ``PlateSolver``
(numpy + numba, float64) and every batched configuration one after the other, and the
table gives the median over rounds of each and of its ratio to ``PlateSolver`` in the
same round. The last column is the time of the three full-box LGF solves of a step (FFT
convolutions, one per stage), timed right after the chunk, over the step's time: the
FFT floor that batching cannot remove. On a GPU the time is taken after
``torch.cuda.synchronize()``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

from sweep.flow import PlateSolver, SolverParams  # noqa: E402
from sweep.flow.batched import BatchedPlateSolver  # noqa: E402


def sync(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize(device)


def plate_chunk(solver: PlateSolver, start, steps: int) -> float:
    state = start
    t = time.perf_counter()
    for _ in range(steps):
        state, _ = solver.step(state, 0.0)
    return (time.perf_counter() - t) / steps


def batched_chunk(bs: BatchedPlateSolver, start, steps: int) -> float:
    state = start
    sync(bs.device)
    t = time.perf_counter()
    for _ in range(steps):
        state, _ = bs.step(state, 0.0)
    sync(bs.device)
    return (time.perf_counter() - t) / (steps * start.size)


def poisson_chunk(bs: BatchedPlateSolver, start, steps: int) -> float:
    """Per-flow time of the three full-box LGF solves that every IF-HERK step makes (one per
    stage): the FFT floor of a step, whatever the rest of it costs."""
    omega = start.omega.clone()
    sync(bs.device)
    t = time.perf_counter()
    for _ in range(3 * steps):
        bs.poisson(omega)
    sync(bs.device)
    return (time.perf_counter() - t) / (steps * start.size)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--batches", type=int, nargs="+", default=[1, 8, 32])
    ap.add_argument("--dtypes", nargs="+", default=["float64", "float32"])
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--kernels", default=None)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--flow-steps", type=int, default=64, help="flow-steps per chunk")
    ap.add_argument("--cache-dir", default=None)
    args = ap.parse_args()
    torch.set_num_threads(1)
    cache = args.cache_dir or os.path.join(tempfile.gettempdir(), "sweep-bench-cache")
    plate = PlateSolver(SolverParams(), cache_dir=cache)
    steady = plate.steady_state()
    configs = {}
    for dtype in args.dtypes:
        bs = BatchedPlateSolver(plate, device=args.device, dtype=dtype, kernels=args.kernels)
        for b in args.batches:
            start = bs.steady_states(b)
            batched_chunk(bs, start, 2)  # warm up (plans, allocations)
            configs[(dtype, b)] = (bs, start)
    plate_chunk(plate, steady, 10)
    times = {key: [] for key in configs}
    ratios = {key: [] for key in configs}
    floors = {key: [] for key in configs}
    ref = []
    for _ in range(args.rounds):
        p = plate_chunk(plate, steady, max(4, args.flow_steps // 4))
        ref.append(p)
        for key, (bs, start) in configs.items():
            steps = max(2, args.flow_steps // key[1])
            t = batched_chunk(bs, start, steps)
            times[key].append(t)
            ratios[key].append(p / t)
            floors[key].append(poisson_chunk(bs, start, steps) / t)
    g = plate.grid
    print(
        f"paper grid {g.nx}×{g.ny}, 1 thread, device {args.device}, "
        f"kernels {configs[next(iter(configs))][0].kernels}, {args.rounds} rounds"
    )
    print(f"PlateSolver (numpy+numba, float64): {1e3 * np.median(ref):.2f} ms per step")
    print(
        "| dtype | B | ms per flow-step | PlateSolver / batched (same round) "
        "| share of the 3 LGF solves |"
    )
    print("|---|---|---|---|---|")
    for (dtype, b), ts in times.items():
        r = np.median(ratios[(dtype, b)])
        f = np.median(floors[(dtype, b)])
        print(f"| {dtype} | {b} | {1e3 * np.median(ts):.2f} | {r:.2f}× | {100 * f:.0f} % |")
    print(
        f"machine: {platform.machine()} {os.cpu_count()} cpus, torch {torch.__version__}, "
        f"numpy {np.__version__}, load {os.getloadavg()[0]:.1f}, "
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}"
    )


if __name__ == "__main__":
    main()
