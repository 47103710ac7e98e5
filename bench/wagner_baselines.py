"""Median returns of the Wagner baselines over 1000 fixed-seed episodes (no lift termination).

    python bench/wagner_baselines.py [--episodes 1000] [--fidelity paper|authors_code]

Episode seeds 0…N−1 (the same for every controller), observation set no_wake, memory 1.
"""

from __future__ import annotations

import argparse

import numpy as np

from sweep.cell.options import make_controller
from sweep.evaluation.rollouts import evaluate


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--fidelity", default="paper", choices=("paper", "authors_code"))
    args = ap.parse_args()
    print(f"{'controller':>14} {'disturbance':>11} {'median':>8} {'min':>8} {'max':>8}")
    for dist in ("smooth", "impulsive"):
        for name in ("none", "lqg", "lqg_designed"):
            recs, _ = evaluate(
                make_controller(name),
                dict(env="wagner", disturbance=dist, fidelity=args.fidelity),
                range(args.episodes),
            )
            r = np.array([x["return"] for x in recs])
            print(f"{name:>14} {dist:>11} {np.median(r):8.1f} {r.min():8.1f} {r.max():8.1f}")


if __name__ == "__main__":
    main()
