"""Wagner env throughput and batched-evaluation time.

    python bench/bench_wagner.py [--steps 200000] [--repeats 5]

Prints single-env steps/s (memory 2, pressure observations, smooth disturbance, the
gymnasium ``step`` API with the memory wrapper), a reference pure-Python implementation
of the same step measured in the same run, and the wall time to evaluate 1000 episodes
with LQG and with a [400, 300] MLP policy (batched). Medians over repeats.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from sweep.envs import make_env  # noqa: E402


def env_steps_per_s(steps: int) -> float:
    env = make_env("wagner", memory=2, obs="pressure", disturbance="smooth")
    env.reset(seed=0)
    a = np.zeros(1, dtype=np.float32)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - t0)


def reference_steps_per_s(steps: int) -> float:
    """A straightforward pure-Python step (lists, loops) of the same model, for scale."""
    from sweep.aero.wagner import WagnerModel

    m = WagnerModel()
    ad, bd, c, d = m.ad.tolist(), m.bd.tolist(), m.c.tolist(), m.d.tolist()
    x = [0.0] * 6
    hist = [[0.0] * 5, [0.0] * 5]
    t0 = time.perf_counter()
    for k in range(steps):
        u = [0.001 * math.sin(k), 0.0]
        cl = sum(ci * xi for ci, xi in zip(c, x, strict=True)) + d[0] * u[0] + d[1] * u[1]
        x = [
            sum(ad[i][j] * x[j] for j in range(6)) + bd[i][0] * u[0] + bd[i][1] * u[1]
            for i in range(6)
        ]
        obs = [x[4], x[3 - 2], cl / 0.02, 0.0, 0.0]
        hist = [hist[1], obs]
        np.array(hist[0] + hist[1], dtype=np.float32)
        _ = 1 - abs(cl) / 0.02
    return steps / (time.perf_counter() - t0)


def eval_seconds(controller_name: str) -> float:
    from sweep.evaluation import evaluate_batched, make_baseline_or_policy

    spec = dict(env="wagner", disturbance="smooth", obs="full_wake", memory=2)
    ctrl = make_baseline_or_policy(controller_name, spec)
    t0 = time.perf_counter()
    evaluate_batched(ctrl, spec, seeds=range(1000))
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=200_000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:
        pass
    env = [env_steps_per_s(args.steps) for _ in range(args.repeats)]
    ref = [reference_steps_per_s(args.steps // 4) for _ in range(args.repeats)]
    print(f"single env (memory 2, pressure): {statistics.median(env):,.0f} steps/s")
    print(f"reference pure-Python step:      {statistics.median(ref):,.0f} steps/s")
    print(f"ratio env / reference:           {statistics.median(env) / statistics.median(ref):.2f}")
    for name in ("lqg", "mlp"):
        times = [eval_seconds(name) for _ in range(args.repeats)]
        print(f"1000 episodes, {name:>3} (batched):     {statistics.median(times):.3f} s")


if __name__ == "__main__":
    main()
