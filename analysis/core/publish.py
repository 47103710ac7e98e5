"""``python -m analysis publish --runs DIR --to DEST``: the compact copy of the run folders.

Copies, for every run folder below ``--runs`` (found as :func:`analysis.core.load.find_runs`
finds them) whose ``status.json`` says ``done``, the files that the figures and tables
are drawn from and those that say how the run was made, under the same relative path in
``DEST``:

- ``config.yaml``, ``command.txt``, ``status.json``, ``evaluations.csv``,
  ``train_episodes.csv``;
- ``.hydra/overrides.yaml`` and ``.hydra/config.yaml`` (``analysis`` reads the first to
  know which paper experiment a run renamed with ``name=`` belongs to);
- ``final/<label>/episodes.csv``, ``series.csv``, ``meta.json``, and ``vorticity.npz``
  when it is under :data:`MAX_NPZ_BYTES` (a larger one is left out and said so: the
  vorticity figure then lacks that run, as ``python -m analysis`` reports); the same of
  the kept ``final@<N>/<label>/`` of an extended run (its results at an earlier budget).

The text files of the launch record (``config.yaml``, ``command.txt``, ``.hydra/*.yaml``)
are copied with a machine path written relative: an absolute ``runs_dir`` (``runs_dir=
/home/me/sweep/runs/study``) becomes the path it had relative to the folder publish runs
from, or from its last ``runs`` component (``runs/study``) when it lies elsewhere, so that
the published copy names no machine's folders (:func:`relative_record`).

- ``policy/`` of a trained run with its final ``model.zip``: the actor's weights, the
  SB3 class and arguments that take them and the model card, made by
  ``python -m sweep.policies`` in a subprocess (docs/policies.md; analysis imports no
  ``sweep``); a run whose ``model.zip`` cannot be read is published without, and said so.

Policies, never checkpoints: no ``*.zip``, ``checkpoints/``, optimiser states, replay
buffers, TensorBoard event files, ``launch.log``, ``.lock`` or ``.hydra/hydra.yaml``.
The list is an allow-list, so a file that a later version of the run folder adds is not
published until it is named here.

A transfer study below ``--runs`` (``python -m sweep.evaluate transfer``: a folder with a
``transfer.json``, :mod:`analysis.studies.transfer`) holds no models and is compact by nature; it
is published whole but for its lock and temporary files and its unfinished tables: its
``transfer.json``, every controller's ``source.json`` and each table that has its
``meta.json`` (the ledger writes it last), with ``episodes.csv`` and ``series.csv``.

A run folder whose published copy is another run (its ``status.json`` was started at
another time: e.g. a run started again from step 0 after its folder was lost with a
machine, under the same ``name=``) is refused, one line each, and the command exits 1:
copying it would replace the published run's rows, policy and final evaluations with
another policy's. Launch the new run under another ``name=``, or pass ``--replace`` to
replace the published one on purpose.

Unfinished runs (``running``, ``interrupted``, ``failed``, no readable status) are skipped,
one line each, unless ``--include-incomplete``. Publishing again updates what changed: a
file is rewritten only when its bytes differ (through a temporary file in the same folder,
then ``os.replace``), and a published file of a copied run that the source no longer holds
among its compact files (e.g. a ``final/`` label removed by a longer relaunch) is removed.
Run folders in ``DEST`` that the source lacks are left alone, so several runs folders can
be published into one ``DEST``; a published ``policy/`` stays when the source has lost its
``model.zip``. The whole copy is planned first: when ``DEST`` would pass
:data:`MAX_TOTAL_BYTES` (``--max-total-mb``) nothing is written.
Prints one line per run copied and the total size.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import zipfile
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .load import SOURCE_FILE, STUDY_FILE, find_runs, find_studies, read_status

#: run-folder files published when present (relative to the run folder)
RUN_FILES: tuple[str, ...] = (
    "config.yaml",
    "command.txt",
    "status.json",
    "evaluations.csv",
    "train_episodes.csv",
    ".hydra/overrides.yaml",
    ".hydra/config.yaml",
)
#: the launch record's text files, copied with absolute run paths written relative
RECORD_FILES: frozenset[str] = frozenset(
    {"config.yaml", "command.txt", ".hydra/overrides.yaml", ".hydra/config.yaml"}
)
#: files of each ``final/<label>/`` published when present
FINAL_FILES: tuple[str, ...] = ("episodes.csv", "series.csv", "meta.json")
#: ``final/<label>/vorticity.npz`` is published only below this size (bytes)
MAX_NPZ_BYTES = 2_000_000
#: the size DEST may reach (bytes): ``results/`` stays a small download
MAX_TOTAL_BYTES = 120_000_000
MB = 1e6


def other_run(run: Path, dest_run: Path) -> str | None:
    """Why ``dest_run`` holds another run than ``run`` (both ``status.json`` name when they
    were started, at different times), or None: the same run, or nothing published yet."""
    mine, theirs = read_status(run), read_status(dest_run)
    if not mine.get("started") or not theirs.get("started") or mine["started"] == theirs["started"]:
        return None
    return (
        f"the published copy is another run (started {theirs['started']}, "
        f"{theirs.get('steps', '?')}/{theirs.get('total_steps', '?')} steps, "
        f"{theirs.get('state', 'unknown')}) than this one (started {mine['started']}, "
        f"{mine.get('steps', '?')}/{mine.get('total_steps', '?')} steps)"
    )


@dataclass
class Published:
    """What publishing one run did."""

    run: Path
    files: int = 0
    written: int = 0
    removed: int = 0
    size: int = 0
    growth: int = 0  # bytes DEST grows by (new and rewritten files less removed ones)
    policy: bool = False  # a policy/ (weights, policy.json, model card) is among the files
    left_out: list[str] = field(default_factory=list)


def final_folders(run: Path) -> list[Path]:
    """``final/`` and the kept ``final@<N>/`` of an extended run (docs/run-folder.md)."""
    return sorted(f for f in (run / "final", *run.glob("final@*")) if f.is_dir())


def compact_files(run: Path, max_npz_bytes: int = MAX_NPZ_BYTES) -> tuple[list[str], list[str]]:
    """The files of run folder ``run`` to publish (relative paths, sorted, ``status.json``
    last), and the notes on the files left out for their size."""
    keep = [name for name in RUN_FILES if (run / name).is_file()]
    left_out = []
    labels = sorted(d for f in final_folders(run) for d in f.iterdir() if d.is_dir())
    for label in labels:
        at = f"{label.parent.name}/{label.name}"
        keep += [f"{at}/{n}" for n in FINAL_FILES if (label / n).is_file()]
        npz = label / "vorticity.npz"
        if npz.is_file():
            size = npz.stat().st_size
            if size < max_npz_bytes:
                keep.append(f"{at}/vorticity.npz")
            else:
                left_out.append(
                    f"{at}/vorticity.npz ({size / MB:.1f} MB ≥ {max_npz_bytes / MB:g} MB)"
                )
    # status.json last: a copy cut short never says "done" beside missing files
    keep.sort(key=lambda rel: (rel == "status.json", rel))
    return keep, left_out


_RUNS_DIR = re.compile(r"^runs_dir:\s*(\S+)\s*$", re.MULTILINE)


def relative_runs_dir(absolute: str, cwd: Path | None = None) -> str:
    """What an absolute ``runs_dir`` is written as in a published copy: relative to
    ``cwd`` (default: the current folder) when it lies below it, else from its last
    component named ``runs`` (``/scratch/me/runs/study`` → ``runs/study``), else its last
    component under ``runs/``."""
    path = Path(absolute)
    here = (cwd or Path.cwd()).resolve()
    if path.is_relative_to(here):
        return str(path.relative_to(here)) or "."
    parts = path.parts
    if "runs" in parts:
        last = len(parts) - 1 - parts[::-1].index("runs")
        return str(Path(*parts[last:]))
    return str(Path("runs", path.name))


def relative_record(text: str, cwd: Path | None = None) -> str:
    """``text`` (a config, command line or Hydra record) with the absolute ``runs_dir`` that
    ``config.yaml`` names, and the current folder, written relative (see
    :func:`relative_runs_dir`). A record holding no absolute path is returned unchanged."""
    absolutes = {m.group(1) for m in _RUNS_DIR.finditer(text) if m.group(1).startswith("/")}
    absolutes |= set(re.findall(r"runs_dir=(/\S+)", text))
    for absolute in sorted(absolutes, key=len, reverse=True):
        text = text.replace(absolute.rstrip("/"), relative_runs_dir(absolute.rstrip("/"), cwd))
    here = str((cwd or Path.cwd()).resolve())
    if len(here) > 1:
        text = text.replace(here + "/", "")
    return text


def write_if_changed(dst: Path, data: bytes) -> bool:
    """Write ``data`` to ``dst`` unless ``dst`` already holds the same bytes; the new file
    is written to a temporary file beside ``dst`` and moved into place with
    ``os.replace``. True when ``dst`` was written."""
    try:
        if dst.stat().st_size == len(data) and dst.read_bytes() == data:
            return False
    except OSError:
        pass
    dst.parent.mkdir(parents=True, exist_ok=True)
    tmp = dst.with_name(f".{dst.name}.tmp-{os.getpid()}")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, dst)
    finally:
        tmp.unlink(missing_ok=True)
    return True


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _published_files(dest_run: Path) -> Iterator[str]:
    """Files already published for a run: those of the allow-list's shapes only."""
    for name in RUN_FILES:
        if (dest_run / name).is_file():
            yield name
    for final in final_folders(dest_run):
        for label in final.iterdir():
            for name in (*FINAL_FILES, "vorticity.npz"):
                if (label / name).is_file():
                    yield f"{final.name}/{label.name}/{name}"


def _put(dst: Path, data: bytes, out: Published, dry_run: bool) -> None:
    """Write ``data`` to ``dst`` where its bytes differ, counting into ``out``."""
    old = dst.stat().st_size if dst.is_file() else 0
    out.size += len(data)
    changed = not (dst.is_file() and old == len(data) and dst.read_bytes() == data)
    if changed:
        out.growth += len(data) - old
    if dry_run:
        out.written += changed
    elif write_if_changed(dst, data):
        out.written += 1


def _copy(src: Path, dest: Path, keep: Sequence[str], out: Published, dry_run: bool) -> None:
    """Copy the files ``keep`` of ``src`` into ``dest`` where their bytes differ (the launch
    record written relative), counting size and writes into ``out``."""
    for rel in keep:
        data = (src / rel).read_bytes()
        if rel in RECORD_FILES:
            data = relative_record(data.decode()).encode()
        _put(dest / rel, data, out, dry_run)


class PolicyUnreadable(Exception):
    """``python -m sweep.policies`` could not make a run's policy (its one line)."""


def policy_files(run: Path) -> dict[str, bytes]:
    """``policy/`` of a trained run with its final ``model.zip`` (the actor's weights,
    ``policy.json`` and the model card, whose command is written relative as the launch
    record is), made by ``python -m sweep.policies`` in a subprocess (analysis imports no
    ``sweep``); ``{}`` for a run without ``model.zip``. PolicyUnreadable when it fails."""
    if not (run / "model.zip").is_file():
        return {}
    if not zipfile.is_zipfile(run / "model.zip"):  # before a subprocess that would say so
        raise PolicyUnreadable(f"{run / 'model.zip'} is not a zip file")
    command = (run / "command.txt").read_text() if (run / "command.txt").is_file() else ""
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run(
            [sys.executable, "-m", "sweep.policies", str(run), tmp,
             "--command", relative_record(command).strip()],
            capture_output=True, text=True, check=False,
        )  # fmt: skip
        if proc.returncode != 0:
            lines = proc.stderr.strip().splitlines() or [f"exit {proc.returncode}"]
            raise PolicyUnreadable(lines[-1].removeprefix("error: "))
        out = Path(tmp)
        return {str(p.relative_to(out)): p.read_bytes() for p in out.rglob("*") if p.is_file()}


def publish_run(
    run: Path,
    dest_run: Path,
    max_npz_bytes: int = MAX_NPZ_BYTES,
    dry_run: bool = False,
    policy: dict[str, bytes] | None = None,
) -> Published:
    """Publish one run folder into ``dest_run`` (see the module docstring); ``policy``: its
    :func:`policy_files`, when already made."""
    keep, left_out = compact_files(run, max_npz_bytes)
    policy = policy_files(run) if policy is None else policy
    out = Published(run, files=len(keep) + len(policy), left_out=left_out, policy=bool(policy))
    # the policy before the run's files: status.json stays last
    for rel, data in sorted(policy.items()):
        _put(dest_run / rel, data, out, dry_run)
    _copy(run, dest_run, keep, out, dry_run)
    for rel in set(_published_files(dest_run)) - set(keep):
        out.removed += 1
        out.growth -= (dest_run / rel).stat().st_size
        if not dry_run:
            (dest_run / rel).unlink()
    if not dry_run:
        for final in final_folders(dest_run):
            for label in final.glob("*/"):
                if label.is_dir() and not any(label.iterdir()):
                    label.rmdir()
    return out


def study_files(study: Path) -> list[str]:
    """The files of transfer study ``study`` to publish (relative paths; module docstring):
    the request, then per controller its ``source.json`` and its complete tables."""
    keep = [STUDY_FILE] if (study / STUDY_FILE).is_file() else []
    for source in sorted(study.rglob(SOURCE_FILE)):
        entry = source.parent
        keep.append(str(source.relative_to(study)))
        for meta in sorted(entry.glob("*/meta.json")):
            keep += [str((meta.parent / n).relative_to(study)) for n in FINAL_FILES
                     if (meta.parent / n).is_file()]  # fmt: skip
    return keep


def _published_study_files(dest: Path) -> Iterator[str]:
    """Files already published for a study: those of :func:`study_files`' shapes only."""
    if (dest / STUDY_FILE).is_file():
        yield STUDY_FILE
    for source in dest.rglob(SOURCE_FILE):
        yield str(source.relative_to(dest))
        for table in source.parent.iterdir():
            for name in FINAL_FILES if table.is_dir() else ():
                if (table / name).is_file():
                    yield str((table / name).relative_to(dest))


def publish_study(study: Path, dest: Path, dry_run: bool = False) -> Published:
    """Publish one transfer study into ``dest``: its files rewritten only where they
    changed, and a published table the study no longer holds complete removed."""
    keep = study_files(study)
    out = Published(study, files=len(keep))
    _copy(study, dest, keep, out, dry_run)
    stale = set(_published_study_files(dest)) - set(keep) if dest.is_dir() else set()
    for rel in sorted(stale):
        out.removed += 1
        if not dry_run:
            (dest / rel).unlink()
            if not any((dest / rel).parent.iterdir()):
                (dest / rel).parent.rmdir()
    return out


def publish(
    runs_dir: Path,
    dest: Path,
    include_incomplete: bool = False,
    max_npz_bytes: int = MAX_NPZ_BYTES,
    dry_run: bool = False,
    echo=print,
    max_total_bytes: int = MAX_TOTAL_BYTES,
    replace: bool = False,
) -> list[Published]:
    """Publish every (finished, unless ``include_incomplete``) run folder below
    ``runs_dir`` into ``dest``; ``echo`` gets the lines to print. Nothing is written when
    ``dest`` would grow past ``max_total_bytes`` (:class:`OverBudget`). A run whose
    published copy is another run (:func:`other_run`) is left as it is unless ``replace``;
    the others are published, then :class:`Refused` names the refused ones."""
    policies: dict[Path, dict[str, bytes] | str] = {}
    refused: list[str] = []
    args = (include_incomplete, max_npz_bytes)
    plan = _publish(runs_dir, dest, *args, True, None, policies, replace, [])
    now = sum(f.stat().st_size for f in dest.rglob("*") if f.is_file()) if dest.is_dir() else 0
    after = now + sum(r.growth for r in plan)
    if after > max_total_bytes:
        raise OverBudget(
            f"publishing would make {dest} {after / MB:.1f} MB (now {now / MB:.1f} MB), over "
            f"its budget of {max_total_bytes / MB:g} MB (--max-total-mb); nothing written"
        )
    echo(f"{dest}: {after / MB:.2f} MB in all once published (budget {max_total_bytes / MB:g} MB)")
    done = _publish(runs_dir, dest, *args, dry_run, echo, policies, replace, refused)
    if refused:
        raise Refused(refused)
    return [r for r in done if r.run.name != STUDY_MARK]


class OverBudget(Exception):
    """Publishing would take DEST past its size budget."""


class Refused(Exception):
    """Some run folders were not published: their published copies are other runs."""

    def __init__(self, runs: list[str]) -> None:
        super().__init__(
            f"{len(runs)} run folder{'s' if len(runs) > 1 else ''} not published, the "
            f"published copy being another run: {', '.join(runs)}; launch the new run under "
            "another name=, or pass --replace to replace the published one"
        )
        self.runs = runs


STUDY_MARK = "\0study"


def _publish_one(
    run: Path,
    dest_run: Path,
    max_npz_bytes: int,
    dry_run: bool,
    policies: dict[Path, dict[str, bytes] | str],
) -> Published:
    """:func:`publish_run` with the run's policy made once for both passes of
    :func:`publish` (in ``policies``; a str: why there is none, said as left out)."""
    if run not in policies:
        try:
            policies[run] = policy_files(run)
        except PolicyUnreadable as exc:
            policies[run] = f"policy/ (no policy made: {exc})"
    made = policies[run]
    res = publish_run(run, dest_run, max_npz_bytes, dry_run, made if isinstance(made, dict) else {})
    if isinstance(made, str):
        res.left_out.append(made)
    return res


def _publish(
    runs_dir: Path,
    dest: Path,
    include_incomplete: bool,
    max_npz_bytes: int,
    dry_run: bool,
    echo: Any,
    policies: dict[Path, dict[str, bytes] | str],
    replace: bool = False,
    refused: list[str] | None = None,
) -> list[Published]:
    """One pass of :func:`publish` (``echo`` None: silent); the studies' results follow the
    runs', marked by :data:`STUDY_MARK` as their ``run`` name."""
    echo = echo or (lambda *_a: None)
    root = runs_dir.resolve()
    runs = find_runs(root)
    done: list[Published] = []
    skipped = n_refused = 0
    for run in runs:
        rel = run.path.relative_to(root)
        state = run.status.get("state") or "unknown (no readable status.json)"
        if not run.complete and not include_incomplete:
            skipped += 1
            echo(f"skipped {rel}: state {state} (--include-incomplete copies it)")
            continue
        other = None if replace else other_run(run.path, dest / rel)
        if other:
            n_refused += 1
            if refused is not None:
                refused.append(str(rel))
            echo(f"refused {rel}: {other}; it stays published (--replace replaces it)")
            continue
        res = _publish_one(run.path, dest / rel, max_npz_bytes, dry_run, policies)
        done.append(res)
        what = "" if run.complete else f", state {state}: incomplete, copied on request"
        if (run.path / ".lock").exists():
            what += ", locked (.lock: a writer may still be adding final/; publish again later)"
        echo(
            f"{'would copy' if dry_run else 'copied'} {rel}: {res.files} files, "
            f"{res.size / MB:.2f} MB, {res.written} written, {res.files - res.written} "
            f"unchanged"
            + (f", {res.removed} removed" if res.removed else "")
            + (", with its policy" if res.policy else "")
            + what
        )
        for note in res.left_out:
            echo(f"  left out {note}")
    studies = []
    for study in find_studies(root):
        rel = study.relative_to(root)
        res = publish_study(study, dest / rel, dry_run)
        studies.append(res)
        tables = sum(1 for f in study_files(study) if f.endswith("/meta.json"))
        locked = (study / ".lock").exists()
        echo(
            f"{'would copy' if dry_run else 'copied'} transfer study {rel}: {tables} tables, "
            f"{res.files} files, {res.size / MB:.2f} MB, {res.written} written, "
            f"{res.files - res.written} unchanged"
            + (f", {res.removed} removed" if res.removed else "")
            + (", locked (.lock: a study may still be writing; publish again later)" * locked)
        )
    total = sum(r.size for r in done) + sum(r.size for r in studies)
    echo(
        f"published {len(done)} of {len(runs)} run folders"
        + (f" and {len(studies)} transfer studies" if studies else "")
        + f" from {runs_dir} to {dest}"
        + (f" ({skipped} unfinished skipped)" if skipped else "")
        + (f" ({n_refused} refused: published copies of other runs)" if n_refused else "")
        + f": {sum(r.written for r in (*done, *studies))} files written, "
        f"total {total / MB:.2f} MB"
    )
    for res in studies:
        res.run = res.run / STUDY_MARK
    return done + studies


INVENTORY_BEGIN = "<!-- inventory:begin (python -m analysis publish rewrites it) -->"
INVENTORY_END = "<!-- inventory:end -->"


def inventory(dest: Path) -> str:
    """What the published folder ``dest`` holds: its size (its ``README.md`` aside) and, per
    launch name, the cells with their finished and unfinished runs, and the transfer
    studies."""
    dest = Path(dest)
    files = [f for f in dest.rglob("*") if f.is_file() and f != dest / "README.md"]
    size = sum(f.stat().st_size for f in files)
    by_name: dict[str, dict[str, list[str]]] = {}
    for run in find_runs(dest):
        cells = by_name.setdefault(str(run.cell.get("name")), {})
        state = run.status.get("state") or "unknown"
        cells.setdefault(run.path.parent.name, []).append(state)
    n_runs = sum(len(states) for cells in by_name.values() for states in cells.values())
    lines = [
        f"{len(files)} files, {size / MB:.1f} MB, {n_runs} run folders:",
        "",
        "| name | cell | runs done | unfinished |",
        "|---|---|---|---|",
    ]
    for name in sorted(by_name):
        for cell, states in sorted(by_name[name].items()):
            done = states.count("done")
            other = sorted({s for s in states if s != "done"})
            rest = ", ".join(f"{states.count(s)} {s}" for s in other) or "—"
            lines.append(f"| `{name}` | `{cell}` | {done} | {rest} |")
    studies = sorted(str(s.relative_to(dest)) for s in find_studies(dest))
    if studies:
        lines += ["", "Transfer studies: " + ", ".join(f"`{s}/`" for s in studies) + "."]
    return "\n".join(lines)


def write_inventory(dest: Path) -> bool:
    """Rewrite the inventory between the markers of ``dest/README.md``; False without them."""
    readme = Path(dest) / "README.md"
    text = readme.read_text() if readme.is_file() else ""
    if INVENTORY_BEGIN not in text or INVENTORY_END not in text.split(INVENTORY_BEGIN, 1)[1]:
        return False
    head, rest = text.split(INVENTORY_BEGIN, 1)
    tail = rest.split(INVENTORY_END, 1)[1]
    readme.write_text(f"{head}{INVENTORY_BEGIN}\n{inventory(dest)}\n{INVENTORY_END}{tail}")
    return True


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m analysis publish",
        description=__doc__.split("\n\n", 1)[0] if __doc__ else None,
    )
    parser.add_argument("--runs", type=Path, default=Path("runs"), help="run folders (searched)")
    parser.add_argument("--to", type=Path, required=True, help="published folder")
    parser.add_argument(
        "--include-incomplete",
        action="store_true",
        help="also copy runs whose status.json is not 'done' (by default skipped and listed)",
    )
    parser.add_argument(
        "--max-npz-mb",
        type=float,
        default=MAX_NPZ_BYTES / MB,
        help=f"largest vorticity.npz copied, MB (default {MAX_NPZ_BYTES / MB:g})",
    )
    parser.add_argument(
        "--max-total-mb",
        type=float,
        default=MAX_TOTAL_BYTES / MB,
        help=f"the size --to may reach, MB (default {MAX_TOTAL_BYTES / MB:g}); over it "
        "nothing is written",
    )
    parser.add_argument(
        "--replace",
        action="store_true",
        help="replace a published run by another run of the same folder (by default refused)",
    )
    parser.add_argument("-n", "--dry-run", action="store_true", help="say what would be copied")
    args = parser.parse_args(argv)
    src, dest = args.runs.resolve(), args.to.resolve()
    if not src.is_dir():
        print(f"analysis publish: --runs {args.runs}: no such folder", file=sys.stderr)
        return 2
    if dest == src or dest.is_relative_to(src):
        print(
            f"analysis publish: --to {args.to} is inside --runs {args.runs}: the copies would "
            "be found as runs the next time; choose a folder outside it",
            file=sys.stderr,
        )
        return 2
    try:
        publish(
            args.runs,
            args.to,
            args.include_incomplete,
            int(args.max_npz_mb * MB),
            args.dry_run,
            max_total_bytes=int(args.max_total_mb * MB),
            replace=args.replace,
        )
    except OverBudget as exc:
        print(f"analysis publish: {exc}", file=sys.stderr)
        return 2
    except Refused as exc:
        if not args.dry_run and write_inventory(args.to):
            print(f"{args.to / 'README.md'}: inventory rewritten")
        print(f"analysis publish: {exc}", file=sys.stderr)
        return 1
    if not args.dry_run and write_inventory(args.to):
        print(f"{args.to / 'README.md'}: inventory rewritten")
    return 0
