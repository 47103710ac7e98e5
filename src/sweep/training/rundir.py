"""The run folder (docs/run-folder.md): fixed names, atomic writes, append-only CSVs."""

from __future__ import annotations

import csv
import io
import json
import os
import platform
import subprocess
import tempfile
import time
from collections.abc import Iterable, Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

EVAL_COLUMNS = (
    "step",
    "eval_disturbance",
    "episode_seed",
    "return",
    "length",
    "cl_l1",
    "alpha_ddot_l1",
    "mean_abs_cl",
    "power_mean",
    "terminated",
    "wall_time",
)
TRAIN_COLUMNS = ("step", "episode", "return", "length", "wall_time")
EPISODE_COLUMNS = tuple(c for c in EVAL_COLUMNS if c not in ("step", "wall_time"))


def atomic_write_text(path: Path, text: str) -> None:
    """Write through a temporary file in the same folder and ``os.replace`` it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _format(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def csv_text(columns: Iterable[str], rows: Iterable[Mapping[str, Any]], header: bool) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    columns = tuple(columns)
    if header:
        w.writerow(columns)
    for row in rows:
        w.writerow([_format(row.get(c)) for c in columns])
    return buf.getvalue()


def read_csv(path: Path) -> list[dict[str, str]]:
    if not path.exists():
        return []
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def append_rows(path: Path, columns: tuple[str, ...], rows: list[Mapping[str, Any]]) -> None:
    """Append whole rows; the file is rewritten atomically so a crash never leaves half a row."""
    old = path.read_text() if path.exists() else ""
    new = csv_text(columns, rows, header=not old)
    atomic_write_text(path, old + new)


def truncate_rows(path: Path, columns: tuple[str, ...], keep) -> int:
    """Keep only the rows for which ``keep(row)`` is true; returns how many were dropped."""
    rows = read_csv(path)
    kept = [r for r in rows if keep(r)]
    if len(kept) != len(rows):
        atomic_write_text(path, csv_text(columns, kept, header=True))
    return len(rows) - len(kept)


def git_commit() -> str | None:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            cwd=Path(__file__).resolve().parent,
        )
        return out.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


def package_versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for name in (
        "sweep",
        "numpy",
        "scipy",
        "torch",
        "stable_baselines3",
        "gymnasium",
        "hydra-core",
    ):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            pass
    return out


def now_iso() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


class RunDir:
    """Paths and writers of one run folder."""

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self.checkpoints = self.path / "checkpoints"
        self.config = self.path / "config.yaml"
        self.command = self.path / "command.txt"
        self.status_file = self.path / "status.json"
        self.evaluations = self.path / "evaluations.csv"
        self.train_episodes = self.path / "train_episodes.csv"
        self.model = self.path / "model.zip"
        self.final = self.path / "final"

    # -- status ------------------------------------------------------------------------
    def status(self) -> dict[str, Any]:
        try:
            return json.loads(self.status_file.read_text())
        except (OSError, ValueError):
            return {}

    def write_status(self, **fields: Any) -> dict[str, Any]:
        st = self.status()
        if not st:
            st = {
                "started": now_iso(),
                "versions": package_versions(),
                "git_commit": git_commit(),
                "host": platform.node(),
            }
        st.update(fields)
        st["updated"] = now_iso()
        atomic_write_text(self.status_file, json.dumps(st, indent=2, default=str) + "\n")
        return st

    # -- checkpoints ---------------------------------------------------------------------
    def checkpoint_path(self, step: int) -> Path:
        return self.checkpoints / f"model_{step}.zip"

    def replay_buffer(self, step: int) -> Path:
        """The replay buffer saved with the checkpoint at ``step`` (only the latest is kept)."""
        return self.checkpoints / f"replay_buffer_{step}.pkl"

    @property
    def latest_marker(self) -> Path:
        return self.checkpoints / "latest.json"

    def latest_checkpoint(self) -> int | None:
        """Step of the latest *complete* checkpoint (model and replay buffer both saved)."""
        try:
            step = int(json.loads(self.latest_marker.read_text())["step"])
        except (OSError, ValueError, KeyError):
            return None
        ok = self.checkpoint_path(step).exists() and self.replay_buffer(step).exists()
        return step if ok else None

    def mark_checkpoint(self, step: int, wall_time: float) -> None:
        text = json.dumps({"step": step, "wall_time": wall_time, "time": time.time()}) + "\n"
        atomic_write_text(self.latest_marker, text)

    def saved_checkpoints(self) -> list[int]:
        steps = []
        for p in self.checkpoints.glob("model_*.zip"):
            try:
                steps.append(int(p.stem.split("_", 1)[1]))
            except ValueError:
                continue
        return sorted(steps)
