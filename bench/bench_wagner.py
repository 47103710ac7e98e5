"""Wagner env throughput and batched-evaluation time.

    python bench/bench_wagner.py [--steps 200000] [--repeats 5]

Prints single-env steps/s (memory 2, pressure observations, smooth disturbance, the
gymnasium ``step`` API with the memory wrapper), a naive reference implementation of
the same step measured in the same run, and the wall time to evaluate 1000 episodes
with LQG and with a [400, 300] MLP policy (batched). Medians over repeats.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections import deque

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

from sweep.cell.options import make_env


def env_steps_per_s(steps: int, via_gym_make: bool = False) -> float:
    kw = dict(memory=2, obs="pressure", disturbance="smooth")
    if via_gym_make:  # adds gymnasium's order-enforcing and passive-checker wrappers
        import gymnasium as gym

        env = gym.make("sweep/Wagner-v0", **kw)
    else:
        env = make_env("wagner", **kw)
    env.reset(seed=0)
    a = np.zeros(1, dtype=np.float32)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - t0)


class NaiveWagnerEnv:
    """A straightforward reference: the same physics written the usual way (numpy per
    quantity, np.clip, np.concatenate, a deque for memory), as a baseline for the ratio."""

    def __init__(self):
        from sweep.aero.wagner import WagnerModel

        m = WagnerModel()
        self.ad, self.bd, self.c, self.d = m.ad, m.bd, m.c, m.d
        self.sensors = np.array([0.0, 0.25])
        self.frames = deque(maxlen=2)

    def reset(self, seed=None):
        self.rng = np.random.default_rng(seed)
        self.h = 0.01 * np.sin(np.arange(200) * 0.3)
        self.x = np.zeros(6)
        self.k = 0
        for _ in range(2):
            self.frames.append(np.zeros(5, dtype=np.float32))
        return np.concatenate(list(self.frames))

    def step(self, action):
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)[0]
        u = np.array([self.h[self.k], 0.1 * a])
        cl = float(self.c @ self.x + self.d @ u)
        am = -2 * (u[0] - self.x[1]) * np.sqrt(0.25 - self.sensors**2)
        cl_cir = self.c[[0, 2, 3]] @ self.x[[0, 2, 3]]
        cir = cl_cir / np.pi * np.sqrt((0.5 - self.sensors) / (0.5 + self.sensors))
        self.x = self.ad @ self.x + self.bd @ u
        self.k += 1
        obs = np.concatenate([[self.x[4], self.x[1], cl / 0.02], (am + cir) / 0.01])
        self.frames.append(obs.astype(np.float32))
        reward = 1.0 - abs(cl) / 0.02
        info = {"c_L": cl, "alpha": self.x[4], "alpha_dot": self.x[1]}
        return np.concatenate(list(self.frames)), reward, abs(cl) > 0.02, self.k >= 200, info


def reference_steps_per_s(steps: int) -> float:
    env = NaiveWagnerEnv()
    env.reset(seed=0)
    a = np.zeros(1, dtype=np.float32)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, _, trunc, _ = env.step(a)
        if trunc:
            env.reset()
    return steps / (time.perf_counter() - t0)


def eval_seconds(controller_name: str) -> float:
    """Wall time of 1000 batched episodes (full wake, memory 2) for LQG or an MLP policy."""
    from sweep.cell.options import make_controller
    from sweep.controllers import PolicyController
    from sweep.evaluation.rollouts import evaluate, spec_lift_index

    spec = dict(env="wagner", disturbance="smooth", obs="full_wake", memory=2)
    if controller_name == "lqg":
        ctrl = make_controller("lqg", spec_lift_index(spec))
    else:
        from stable_baselines3 import TD3

        from sweep.cell.options import make_env

        model = TD3("MlpPolicy", make_env(**spec), policy_kwargs=dict(net_arch=[400, 300]))
        ctrl = PolicyController(model)
    t0 = time.perf_counter()
    evaluate(ctrl, spec, seeds=range(1000))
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
    via = [env_steps_per_s(args.steps // 4, True) for _ in range(args.repeats)]
    print(f"single env (memory 2, pressure): {statistics.median(env):,.0f} steps/s")
    print(f"same through gymnasium.make:     {statistics.median(via):,.0f} steps/s")
    print(f"reference naive numpy env:       {statistics.median(ref):,.0f} steps/s")
    print(f"ratio env / reference:           {statistics.median(env) / statistics.median(ref):.2f}")
    for name in ("lqg", "mlp"):
        times = [eval_seconds(name) for _ in range(args.repeats)]
        print(f"1000 episodes, {name:>3} (batched):     {statistics.median(times):.3f} s")


if __name__ == "__main__":
    main()
