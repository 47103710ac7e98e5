"""What a run's agent sees: each observation feature's values against its scale.

    python bench/obs_readings.py RUN [--disturbance two_pulses] [--episodes 2]
        [--policy latest|<step>|none] [--terminate-on-lift]

``RUN`` is a run folder (its ``config.yaml`` rebuilds the cell: env, observation set,
memory, scales). The script plays ``--episodes`` episodes of ``--disturbance`` at the final
evaluations' episode seeds (2 000 000 + i) with the run's policy (``latest`` checkpoint, a
step, or ``none`` for no control) and prints, per feature of the newest frame (α, α̇, the
lift c_L/s_L, then the set's extras, e.g. the pressure jumps Δp/scale), the median and the
99th percentile of |value| and the share of |value| > 1 and > 5. A feature whose values
stay far below 1 barely moves the first layer of a network initialised for unit inputs; one
far above 1 dominates it. Prints a closing line comparing the extras' typical magnitude
with the base features'.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from sweep.controllers.base import NoControl  # noqa: E402
from sweep.ledger.final import load_controller, run_cell_of  # noqa: E402

SEED_BASE = 2_000_000


def readings(run: Path, disturbance: str, episodes: int, policy: str, terminate: bool):
    """(feature names, (n_steps, d) newest frames, the checkpoint step or None)."""
    cell = run_cell_of(run, (disturbance,))
    env = cell.make_env(disturbance, terminate_on_lift=terminate)
    if policy == "none":
        controller, step = NoControl(lift_index=cell.lift_index), None
    else:
        controller, step = load_controller(cell, "latest" if policy == "latest" else int(policy))
    d = cell.obs.size
    frames = []
    for i in range(episodes):
        controller.reset(1)
        obs, _ = env.reset(seed=SEED_BASE + i)
        done = False
        while not done:
            frames.append(np.asarray(obs, float)[-d:])
            action, _ = controller.predict(obs, deterministic=True)
            obs, _, terminated, truncated, _ = env.step(np.asarray(action).reshape(-1))
            done = terminated or truncated
    env.close()
    return cell.obs.names, np.array(frames), step


def table(names, frames: np.ndarray) -> list[str]:
    mag = np.abs(frames)
    lines = [f"{'feature':>12} {'median|x|':>10} {'p99|x|':>10} {'>1':>6} {'>5':>6}"]
    for j, name in enumerate(names):
        m = mag[:, j]
        lines.append(
            f"{name:>12} {np.median(m):10.3g} {np.quantile(m, 0.99):10.3g} "
            f"{np.mean(m > 1):6.1%} {np.mean(m > 5):6.1%}"
        )
    return lines


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("run", type=Path)
    p.add_argument("--disturbance", default=None, help="default: the run's training disturbance")
    p.add_argument("--episodes", type=int, default=2)
    p.add_argument("--policy", default="latest", help="latest | <checkpoint step> | none")
    p.add_argument("--terminate-on-lift", action="store_true")
    args = p.parse_args(argv)
    if not (args.run / "config.yaml").exists():
        p.error(f"{args.run}: not a run folder (no config.yaml)")
    disturbance = args.disturbance or run_cell_of(args.run).disturbance
    names, frames, step = readings(
        args.run, disturbance, args.episodes, args.policy, args.terminate_on_lift
    )
    who = "no control" if args.policy == "none" else f"policy at step {step}"
    print(f"{args.run}: {len(frames)} steps of {args.episodes} {disturbance} episodes, {who}")
    print("\n".join(table(names, frames)))
    base, extra = np.abs(frames[:, :3]), np.abs(frames[:, 3:])
    if extra.size:
        ratio = np.median(extra) / max(np.median(base), 1e-12)
        print(
            f"extras' median |x| = {np.median(extra):.3g}, base features' = {np.median(base):.3g} "
            f"(ratio {ratio:.3g})"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
