"""``python -m analysis --runs DIR --out DIR [--include-incomplete]``: every figure and table
whose finished runs exist (unfinished ones are listed, and drawn marked on request).

Prints a short summary: one line per figure or table drawn, one line per figure lacking
data with the command that would produce it (``-v``: each file written and every missing
cell). Exits 0 on partial or no data.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path

from .figures import make_all
from .load import load_all
from .report import report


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
    parser.add_argument(
        "-v", "--verbose", action="store_true", help="list every file and every missing cell"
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

    print("\n".join(report(results, args.runs, args.out, args.verbose)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
