"""The Hydra app: ``python -m sweep.launch [group=option ...] [-m seed=0-9]``.

Each job trains (or, for a baseline agent, evaluates) one cell × seed into its run folder
(docs/run-folder.md). ``seed=A-B`` means the inclusive range A…B: Hydra itself would read
it as the string "A-B", so it is rewritten to ``seed=range(A,B+1)`` before Hydra parses
the command line (lists such as ``seed=0-4,7`` expand to explicit values).
"""

from __future__ import annotations

import logging
import os
import re
import shlex
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from sweep.base.config_errors import ConfigError
from sweep.cell.compose import register

CONF_DIR = str(Path(__file__).resolve().parents[2] / "conf")
RANGE_KEYS = ("seed",)  # integer keys whose A-B values are ranges (never dates or paths)
_RANGE = re.compile(r"^(\d+)-(\d+)$")

log = logging.getLogger("sweep.launch")


def expand_ranges(argv: list[str]) -> list[str]:
    """Rewrite ``seed=A-B`` (and comma lists of ints and ranges) for Hydra."""
    out = []
    for arg in argv:
        key, sep, value = arg.partition("=")
        bare = key.lstrip("+~")
        if not sep or bare not in RANGE_KEYS or "-" not in value or value.startswith("range("):
            out.append(arg)
            continue
        items = []
        for part in value.split(","):
            m = _RANGE.match(part.strip())
            if m:
                a, b = int(m.group(1)), int(m.group(2))
                if a > b:
                    raise ConfigError(
                        f"{bare} range {part!r} is empty: write {bare}=A-B with A ≤ B"
                    )
                items.append((a, b))
            elif part.strip().isdigit():
                items.append((int(part), int(part)))
            else:
                raise ConfigError(
                    f"malformed {bare} value {value!r}: expected {bare}=A-B (inclusive integer "
                    f"range, A ≤ B), e.g. {bare}=0-9, or a comma list such as {bare}=0-4,7"
                )
        if len(items) == 1:
            out.append(f"{key}=range({items[0][0]},{items[0][1] + 1})")
        else:
            vals = [str(v) for a, b in items for v in range(a, b + 1)]
            out.append(f"{key}={','.join(vals)}")
    return out


register()

#: Exit codes: 2 a rejected value (nothing started), 3 the run folder is held by another launch.
EXIT_CONFIG, EXIT_LOCKED = 2, 3


def _fail(exc: BaseException, code: int) -> None:
    """One line on stderr and exit ``code``; the full traceback with HYDRA_FULL_ERROR=1."""
    if os.environ.get("HYDRA_FULL_ERROR") == "1":
        raise exc
    print(f"error: {exc}", file=sys.stderr)
    raise SystemExit(code) from None


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="config")
def main(cfg: DictConfig) -> float | None:
    from hydra.types import RunMode

    from sweep.cell.compose import check_folder, compose
    from sweep.engines import runner
    from sweep.ledger.lock import LockHeld
    from sweep.ledger.signals import as_interrupted, stop_on_signals

    out = HydraConfig.get().runtime.output_dir
    command = "python -m sweep.launch " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    multirun = HydraConfig.get().mode == RunMode.MULTIRUN
    try:
        cell = compose(cfg)
        check_folder(cell, out)
        with stop_on_signals():
            status = runner(cell.config.engine).run(cell, command)
    except (ConfigError, LockHeld) as exc:
        if multirun:  # Hydra runs the other jobs and fails at the end
            log.error("%s", exc)
            raise
        _fail(exc, EXIT_CONFIG if isinstance(exc, ConfigError) else EXIT_LOCKED)
    except BaseException as exc:
        stop = as_interrupted(exc)  # also when a library turned it into another error
        if stop is None:
            raise
        log.warning("%s: %s; status.json says interrupted, relaunch to resume", out, stop)
        raise SystemExit(128 + stop.signum) from None
    return status.get("steps")


def hoist_multirun(argv: list[str]) -> list[str]:
    """Put ``-m``/``--multirun`` first: the card's ``env=viscous obs=pressure -m seed=0-9``
    would otherwise split Hydra's positional overrides and fail in argparse."""
    flags = [a for a in argv if a in ("-m", "--multirun")]
    return flags[:1] + [a for a in argv if a not in ("-m", "--multirun")]


def _inspects(args: list[str]) -> bool:
    """``--cfg``, ``--info`` and Hydra's other flags show something and train nothing."""
    return any(a.split("=", 1)[0] in ("--cfg", "-c", "--info", "-i", "--hydra-help", "--version")
               for a in args)  # fmt: skip


def cli(argv: list[str] | None = None) -> None:
    from sweep.ledger.lock import LockHeld
    from sweep.preflight import preflight

    argv = sys.argv[1:] if argv is None else argv
    asks_help = "--help" in argv or "-h" in argv
    dry_run = "--dry-run" in argv  # checks and says what it would cost, trains nothing
    argv = [a for a in argv if a not in ("--help", "-h", "--dry-run")]
    cells: list = []
    try:  # --help, --cfg and --info check their overrides as a launch does
        args = hoist_multirun(expand_ranges(argv))
        preflight(args, CONF_DIR, cells)
    except ConfigError as exc:
        _fail(exc, EXIT_CONFIG)
    except LockHeld as exc:
        if not asks_help and not _inspects(args):
            _fail(exc, EXIT_LOCKED)
    if asks_help:
        from sweep.launch_help import help_text

        print(help_text(), end="")
        raise SystemExit(0)
    if not _inspects(args) and cells:
        from sweep.cost_line import cost_line

        print(cost_line(cells, args), flush=True)
    if dry_run:
        raise SystemExit(0)
    from sweep.preflight import split_hydra_flags

    flags, overrides, _ = split_hydra_flags(args)  # Hydra's argparse wants its flags first
    sys.argv = [sys.argv[0], *flags, *overrides]
    main()


if __name__ == "__main__":
    cli()
