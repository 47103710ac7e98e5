"""``python -m analysis --runs DIR --out DIR [--include-incomplete]``: every figure and table
whose finished runs exist (unfinished ones are listed, and drawn marked on request).

Prints each file written and, for every figure or table that lacks data, the missing cells
and the exact command that would produce them. Exits 0 on partial or no data.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path

from .figures import make_all
from .load import load_all


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis", description=__doc__)
    parser.add_argument("--runs", type=Path, default=Path("runs"), help="run folders (searched)")
    parser.add_argument("--out", type=Path, default=Path("figures"), help="output directory")
    parser.add_argument(
        "--formats", default="png,pdf", help="figure formats, comma-separated (default png,pdf)"
    )
    parser.add_argument(
        "--include-incomplete",
        action="store_true",
        help="also draw runs whose status.json is not 'done' (marked on every figure and in "
        "summary.md); by default they are left out and listed",
    )
    args = parser.parse_args(argv)
    formats = tuple(f.strip() for f in args.formats.split(",") if f.strip())

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        data = load_all(args.runs, include_incomplete=args.include_incomplete)
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    print(
        f"analysis: {len(data.runs)} run folders under {args.runs}, experiments: "
        f"{', '.join(data.names) or 'none'}"
    )
    if data.incomplete:
        how = (
            "drawn and marked (--include-incomplete)"
            if args.include_incomplete
            else "left out of every figure and table (--include-incomplete draws them, marked)"
        )
        print(f"incomplete runs ({len(data.incomplete)}), {how}:")
        for run in data.incomplete:
            print(f"  {run.describe()}")
    results = make_all(data, args.out, formats)

    written = 0
    for r in results:
        title = r.figure if r.experiment is None else f"{r.figure} [{r.experiment}]"
        state = "drawn" if r.files else "not drawn"
        if r.files and r.missing:
            state = "drawn from partial data"
        print(f"\n{title}: {state}")
        for path in r.files:
            print(f"  wrote {path}")
        written += len(r.files)
        if r.missing:
            print("  missing:")
            for line in r.missing:
                print(f"    {line}")
            for command in r.commands:
                print(f"  produce with: {command}")
    incomplete = sum(bool(r.missing) for r in results)
    print(f"\nanalysis: wrote {written} files to {args.out}; {incomplete} figures/tables lack data")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
