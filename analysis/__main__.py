"""``python -m analysis --runs DIR --out DIR``: every figure and table whose runs exist.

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
        "-v", "--verbose", action="store_true", help="list every file and every missing cell"
    )
    args = parser.parse_args(argv)
    formats = tuple(f.strip() for f in args.formats.split(",") if f.strip())

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        data = load_all(args.runs)
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    print(
        f"analysis: {len(data.runs)} run folders under {args.runs}, experiments: "
        f"{', '.join(data.names) or 'none'}"
    )
    results = make_all(data, args.out, formats)

    print("\n".join(report(results, args.runs, args.out, args.verbose)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
