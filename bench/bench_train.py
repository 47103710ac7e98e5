"""TD3 training throughput in the learning phase at the paper's settings.

    python bench/bench_train.py [--steps 3000] [--warmup 1000] [--repeats 3]

Measures env steps/s after ``learning_starts`` (one gradient step per env step,
[400, 300] nets, batch 256, Wagner env with pressure and memory 2) for

  A. one process with torch's default threads (the naive setup), and
  B. the project's default local setup: one single-thread process per core, two here,
     run side by side (aggregate steps/s);

and prints the ratio B / A, all measured in the same run. Medians over repeats.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time


def worker(threads: int, steps: int, warmup: int, seed: int) -> None:
    import torch
    from stable_baselines3 import TD3
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.noise import NormalActionNoise

    from sweep.cell.options import make_env

    if threads > 0:
        torch.set_num_threads(threads)
    import numpy as np

    env = make_env("wagner", memory=2, obs="pressure", disturbance="smooth")

    class Timer(BaseCallback):
        t0: float | None = None

        def _on_step(self) -> bool:
            if self.num_timesteps == warmup:
                self.t0 = time.perf_counter()
            return True

    timer = Timer()
    model = TD3(
        "MlpPolicy",
        env,
        learning_rate=1e-3,
        buffer_size=1_000_000,
        learning_starts=warmup,
        batch_size=256,
        tau=0.005,
        gamma=0.98,
        train_freq=(1, "episode"),
        gradient_steps=-1,
        policy_delay=2,
        target_policy_noise=0.1,
        target_noise_clip=0.5,
        action_noise=NormalActionNoise(np.zeros(1), 0.1 * np.ones(1)),
        policy_kwargs={"net_arch": [400, 300]},
        seed=seed,
        device="cpu",
    )
    model.learn(warmup + steps, callback=timer)
    rate = (model.num_timesteps - warmup) / (time.perf_counter() - timer.t0)
    print(json.dumps({"steps_per_s": rate, "threads": torch.get_num_threads()}))


def spawn(threads: int, steps: int, warmup: int, seed: int) -> subprocess.Popen:
    env = {**os.environ}
    if threads > 0:
        env["OMP_NUM_THREADS"] = str(threads)
    return subprocess.Popen(
        [sys.executable, __file__, "--worker", str(threads), str(steps), str(warmup), str(seed)],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )


def collect(procs: list[subprocess.Popen]) -> list[dict]:
    out = []
    for p in procs:
        stdout, _ = p.communicate()
        out.append(json.loads(stdout.strip().splitlines()[-1]))
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--warmup", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--worker", nargs=4, type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker(*args.worker)
        return
    cores = os.cpu_count() or 1
    single, parallel, ratios = [], [], []
    for r in range(args.repeats):
        (a,) = collect([spawn(0, args.steps, args.warmup, r)])
        b = collect([spawn(1, args.steps, args.warmup, r + 100 + i) for i in range(cores)])
        single.append(a["steps_per_s"])
        parallel.append(sum(x["steps_per_s"] for x in b))
        ratios.append(parallel[-1] / single[-1])
        print(
            f"repeat {r}: A {single[-1]:.1f} steps/s ({a['threads']} threads), "
            f"B {parallel[-1]:.1f} steps/s ({cores} x 1 thread)",
            flush=True,
        )
    print(f"A  one process, default threads:     {statistics.median(single):.1f} steps/s")
    print(f"B  {cores} single-thread processes (sum): {statistics.median(parallel):.1f} steps/s")
    print(f"B / A:                                {statistics.median(ratios):.2f}")


if __name__ == "__main__":
    main()
