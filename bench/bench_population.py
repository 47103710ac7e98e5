"""Population engine vs SB3: aggregate learning-phase env steps/s, measured side by side.

    python bench/bench_population.py [--sizes 1 10 30] [--precisions fp32 bf16]
                                     [--seconds 5] [--sb3-steps 300] [--repeats 1]

The paper's settings (TD3 [400, 300], batch 256, one gradient step per env step,
train_freq one episode), Wagner env with pressure and memory 2, lift termination on.

- SB3: ``bench/bench_train.py``'s worker, one single-thread process per core run side by
  side (the project's default local setup), learning-phase steps/s summed.
- Population, P members (``sweep.engines.population``), in one process with torch's threads (all
  cores) and, for P ≥ 2, as one single-thread process per core holding P / cores members
  each, run side by side (aggregate summed). Each worker warms up (one random episode, one
  policy episode) and then times (a) the learning-phase collection of that policy episode
  for all members and (b) batched updates for ``--seconds``; in steady state every member
  env step is followed by one update, so the aggregate rate is
  S / (t_collect + (S / P) · t_update) for the S member steps collected.

SB3 is measured before and after the population runs of each repeat (the machines here
are shared and their load drifts); prints one line per measurement and the ratios of the
medians to SB3's median.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def population_worker(p: int, precision: str, threads: int, seconds: float, seed: int) -> None:
    import numpy as np
    import torch

    from sweep.engines.population.buffer import PopulationReplayBuffer
    from sweep.engines.population.collect import WagnerMembers
    from sweep.engines.population.learner import PopulationTD3, TD3Settings
    from sweep.engines.population.schedule import MemberSchedule
    from sweep.engines.population.streams import MemberStreams
    from sweep.engines.population.trainer import PopulationTrainer

    if threads > 0:
        torch.set_num_threads(threads)
    spec = {"env": "wagner", "memory": 2, "obs": "pressure", "disturbance": "smooth"}
    envs = WagnerMembers([spec] * p)
    learner = PopulationTD3(p, envs.obs_dim, 1, TD3Settings(), precision=precision)
    with torch.no_grad():  # nn.Linear's default init range; the values do not change timing
        for layers in (learner.actor, learner.critic):
            for w, b in layers:
                bound = 1.0 / w.shape[1] ** 0.5
                w.uniform_(-bound, bound)
                b.uniform_(-bound, bound)
    buffer = PopulationReplayBuffer(p, 20_000, envs.obs_dim, 1)
    streams = [MemberStreams(seed + m) for m in range(p)]
    schedules = [MemberSchedule(10**9, 200, 10**9) for _ in range(p)]
    tr = PopulationTrainer(learner, buffer, envs, streams, schedules, 0.1)
    members = list(range(p))
    tr.collect(members)  # random warm-up episode (learning_starts = 200 = its length)
    steps0, t0 = tr.timing.env_steps, time.perf_counter()
    tr.collect([m for m in members if schedules[m].owed == 0])  # policy phase
    while any(s.owed == 0 for s in schedules):  # lift terminations: until all owe updates
        tr.collect([m for m in members if schedules[m].owed == 0])
    t_collect = time.perf_counter() - t0
    collected = tr.timing.env_steps - steps0
    train = np.ones(p, dtype=bool)
    episode = max(1, collected // p)

    def owe() -> None:  # a member owes one episode's updates after each rollout
        for s in schedules:
            if s.owed <= 0:
                s.owed = episode

    owe()
    tr.update(train)  # first update (allocations)
    n, t0 = 0, time.perf_counter()
    while n < 2 or time.perf_counter() - t0 < seconds:
        owe()
        tr.update(train)
        n += 1
    t_update = (time.perf_counter() - t0) / n
    rate = collected / (t_collect + collected / p * t_update)
    out = {"steps_per_s": rate, "updates": n, "t_update": t_update, "t_collect": t_collect}
    out.update(collected=collected, threads=torch.get_num_threads())
    print(json.dumps(out))


def interleaved(sizes, precisions, repeats: int) -> None:
    """Per-update cost in one single-thread process, SB3 ``TD3.train`` and the population
    taking turns (so load drift hits both alike): ms per member update and the ratio."""
    import numpy as np
    import torch
    from stable_baselines3 import TD3
    from stable_baselines3.common.logger import Logger

    from sweep.cell.options import make_env
    from sweep.engines.population.buffer import PopulationReplayBuffer
    from sweep.engines.population.learner import PopulationTD3, TD3Settings

    torch.set_num_threads(1)
    env = make_env("wagner", memory=2, obs="pressure", disturbance="smooth")
    model = TD3(
        "MlpPolicy",
        env,
        buffer_size=2000,
        batch_size=256,
        gamma=0.98,
        target_policy_noise=0.1,
        policy_kwargs={"net_arch": [400, 300]},
        seed=0,
        device="cpu",
    )
    model.set_logger(Logger(folder=None, output_formats=[]))
    rng = np.random.default_rng(0)
    d = env.observation_space.shape[0]
    for _ in range(1000):
        model.replay_buffer.add(
            rng.normal(size=(1, d)),
            rng.normal(size=(1, d)),
            rng.uniform(-1, 1, (1, 1)),
            rng.normal(size=1),
            np.array([False]),
            [{}],
        )
    print("\ninterleaved, one process, 1 thread: ms per member update (SB3 / population)")
    for prec in precisions:
        for p in sizes:
            learner = PopulationTD3(p, d, 1, TD3Settings(), precision=prec)
            buf = PopulationReplayBuffer(p, 1000, d, 1)
            for m in range(p):
                buf.add(m, {k: rng.normal(size=(1000, t.shape[-1])) for k, t in buf.data.items()})
            train, noise = np.ones(p, dtype=bool), torch.zeros(p, 256, 1)
            learner.update(buf.sample(rng.integers(0, 1000, (p, 256))), noise, train)
            ratios = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                model.train(gradient_steps=5, batch_size=256)
                t_sb3 = (time.perf_counter() - t0) / 5
                n = max(1, 10 // p)
                t0 = time.perf_counter()
                for _ in range(n):
                    learner.update(buf.sample(rng.integers(0, 1000, (p, 256))), noise, train)
                t_pop = (time.perf_counter() - t0) / (n * p)
                ratios.append(t_sb3 / t_pop)
                print(
                    f"  P={p:3d} {prec}: SB3 {t_sb3 * 1e3:6.1f}  population {t_pop * 1e3:6.1f}"
                    f"  ratio {ratios[-1]:.2f}",
                    flush=True,
                )
            print(f"  P={p:3d} {prec}: median ratio {statistics.median(ratios):.2f}")


def spawn_population(p, precision, threads, seconds, seed) -> subprocess.Popen:
    env = {**os.environ, "OMP_NUM_THREADS": str(threads)} if threads > 0 else {**os.environ}
    args = [sys.executable, __file__, "--worker", str(p), precision, str(threads)]
    args += [str(seconds), str(seed)]
    return subprocess.Popen(args, stdout=subprocess.PIPE, text=True, env=env)


def collect(procs) -> list[dict]:
    out = []
    for proc in procs:
        stdout, _ = proc.communicate()
        out.append(json.loads(stdout.strip().splitlines()[-1]))
    return out


def sb3_aggregate(cores: int, steps: int, seed: int) -> float:
    sys.path.insert(0, str(HERE))
    from bench_train import collect as sb3_collect
    from bench_train import spawn

    res = sb3_collect([spawn(1, steps, 400, seed + i) for i in range(cores)])
    return sum(r["steps_per_s"] for r in res)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 10, 30])
    ap.add_argument("--precisions", nargs="+", default=["fp32", "bf16"])
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--sb3-steps", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--interleaved", action="store_true", help="only the per-update ratio")
    ap.add_argument("--worker", nargs=5, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        p, prec, th, sec, seed = args.worker
        population_worker(int(p), prec, int(th), float(sec), int(seed))
        return
    if args.interleaved:
        interleaved(args.sizes, args.precisions, max(3, args.repeats))
        return
    cores = os.cpu_count() or 1
    results: dict[str, list[float]] = {}

    def note(key, value):
        results.setdefault(key, []).append(value)
        print(f"  {key}: {value:.1f} env steps/s", flush=True)

    sb3 = f"SB3 {cores} x 1 thread"
    for r in range(args.repeats):
        print(f"repeat {r}", flush=True)
        note(sb3, sb3_aggregate(cores, args.sb3_steps, 100 * r))
        for prec in args.precisions:
            for p in args.sizes:
                for threads in (0, 1) if p == 1 else (0,):
                    (one,) = collect([spawn_population(p, prec, threads, args.seconds, 1000 * r)])
                    key = f"population P={p} {prec}, 1 process x {one['threads']} threads"
                    note(key, one["steps_per_s"])
                if p >= cores:
                    each = p // cores
                    procs = [
                        spawn_population(each, prec, 1, args.seconds, 1000 * r + 100 * i)
                        for i in range(cores)
                    ]
                    agg = sum(x["steps_per_s"] for x in collect(procs))
                    note(f"population P={p} {prec}, {cores} processes x 1 thread", agg)
        note(sb3, sb3_aggregate(cores, args.sb3_steps, 100 * r + 50))  # load drifts: again
    base = statistics.median(results[sb3])
    print("\nmedians (env steps/s, ratio to SB3 measured in the same run):")
    for key, vals in results.items():
        med = statistics.median(vals)
        print(f"  {key:55s} {med:8.1f}   {med / base:5.2f}x")


if __name__ == "__main__":
    main()
