"""``make demo``: a small sweep, its baselines, final evaluations and every figure it allows.

    python -m sweep.demo [--runs runs] [--figures figures/demo]

Every run goes to ``<runs>/demo/<cell>/seed_<n>`` (the experiment name ``demo``, the
impulse response included), and ``analysis`` reads ``<runs>/demo``.

1. TD3 at smoke scale on the Wagner env: observation sets no_wake and pressure, memory 2,
   seeds 0 and 1, one job per core (joblib);
2. the no-control and LQG baselines, and the LQG impulse response;
3. final evaluations (100 smooth and 100 impulsive episodes per run);
4. ``python -m analysis`` on the run folders.
Each step is the same command a user would type; they are printed as they run.
"""

from __future__ import annotations

import argparse
import shlex
import subprocess
import sys
import time


def step(title: str, args: list[str]) -> None:
    print(f"\n== {title}\n$ {' '.join(shlex.quote(a) for a in args)}", flush=True)
    t0 = time.perf_counter()
    subprocess.run(args, check=True)
    print(f"   ({time.perf_counter() - t0:.0f} s)", flush=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", default="runs", help="runs_dir: the demo writes <runs>/demo/")
    ap.add_argument("--figures", default="figures/demo", help="where figures are written")
    args = ap.parse_args()
    py = sys.executable
    t0 = time.perf_counter()
    try:
        step(
            "TD3, smoke scale: 2 observation sets x 2 seeds",
            [
                py,
                "-m",
                "sweep.launch",
                "experiment=demo",
                f"runs_dir={args.runs}",
                "launcher=joblib",
                "progress=log",
                "-m",
            ],
        )
        step(
            "baselines: no control and the paper's LQG",
            [
                py,
                "-m",
                "sweep.launch",
                "experiment=demo",
                f"runs_dir={args.runs}",
                "-m",
                "agent=none,lqg",
                "obs=no_wake",
                "seed=0",
            ],
        )
        step(
            "impulse response with LQG output feedback",
            [
                py,
                "-m",
                "sweep.launch",
                "experiment=wagner_responses",
                "name=demo",
                f"runs_dir={args.runs}",
            ],
        )
        step(
            "figures and tables",
            [py, "-m", "analysis", "--runs", f"{args.runs}/demo", "--out", args.figures],
        )
    except subprocess.CalledProcessError as exc:
        print(f"demo failed at: {' '.join(map(str, exc.cmd))}", file=sys.stderr)
        return exc.returncode or 1
    print(f"\nDemo done in {time.perf_counter() - t0:.0f} s.")
    print(f"Run folders: {args.runs}/demo/   Figures and tables: {args.figures}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
