"""Wall time of viscous baseline evaluations, numpy (one flow at a time) vs the batched
torch backend, on the episodes ``experiment=viscous_baselines`` evaluates.

    python bench/bench_viscous_eval.py [--episodes 16] [--gain 0.5] [--disturbance two_pulses]
        [--backends numpy torch:float64 torch:float32] [--batch B]

Runs ``sweep.evaluation.rollouts.evaluate`` (what ``final_evals`` calls) on the viscous_baselines
cell's env spec (memory 4, obs no_wake, forcing authors_code, no lift termination) for
the final-evaluation seeds 2 000 000 + i, i < episodes, with proportional control of gain
``--gain`` (0: no control). Each backend runs twice, in the order given and then reversed,
so a drift of the shared machine's load shows; it prints seconds per episode of each run,
their mean, and the largest difference in return between backends (the same episodes).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

from sweep.controllers.base import NoControl, Proportional, lift_index  # noqa: E402
from sweep.evaluation.rollouts import evaluate  # noqa: E402
from sweep.evaluation.viscous import evaluate_viscous_batched  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--episodes", type=int, default=16)
    ap.add_argument("--gain", type=float, default=0.5)
    ap.add_argument("--disturbance", default="two_pulses")
    ap.add_argument("--backends", nargs="+", default=["numpy", "torch:float64", "torch:float32"])
    ap.add_argument("--batch", type=int, default=None, help="members per wave (default by device)")
    args = ap.parse_args()
    torch.set_num_threads(1)
    spec = {"env": "viscous", "memory": 4, "obs": "no_wake", "fidelity": "paper"}
    spec.update(disturbance=args.disturbance, forcing="authors_code")
    seeds = [2_000_000 + i for i in range(args.episodes)]
    idx = lift_index(3, 4)
    ctrl = Proportional(args.gain, idx) if args.gain else NoControl(idx)
    evaluate(ctrl, spec, seeds[:1])  # warm up: operators, steady state, numba
    evaluate_viscous_batched(ctrl, {**spec, "backend": "torch"}, seeds[:1])
    times: dict[str, list[float]] = {b: [] for b in args.backends}
    returns: dict[str, np.ndarray] = {}
    for order in (args.backends, args.backends[::-1]):
        for name in order:
            backend, _, dtype = name.partition(":")
            t = time.perf_counter()
            if backend == "numpy":
                recs, _ = evaluate(ctrl, spec, seeds)
            else:
                s = {**spec, "backend": "torch", "dtype": dtype or "float64"}
                recs, _ = evaluate_viscous_batched(ctrl, s, seeds, batch=args.batch)
            times[name].append((time.perf_counter() - t) / len(seeds))
            returns[name] = np.array([r["return"] for r in recs])
            print(f"{name}: {times[name][-1]:.3f} s per episode", flush=True)
    base = args.backends[0]
    print(f"{len(seeds)} episodes of {args.disturbance}, gain {args.gain}, batch {args.batch}")
    for name, ts in times.items():
        ratio = np.mean(times[base]) / np.mean(ts)
        diff = np.max(np.abs(returns[name] - returns[base]))
        print(
            f"| {name} | {ts[0]:.3f}, {ts[1]:.3f} | {np.mean(ts):.3f} | {ratio:.2f}× | {diff:.1e} |"
        )
    print(f"load {os.getloadavg()[0]:.1f}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")


if __name__ == "__main__":
    main()
