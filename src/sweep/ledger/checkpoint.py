"""Resume checkpoints of a run folder: how they commit, verify and fall back (any engine).

**Where.** A resume checkpoint is taken at a rollout boundary: the start of SB3's
``collect_rollouts``, after the previous episode's gradient steps and the env's reset. With
``train_freq = (1, "episode")`` nothing is in flight there except the new episode's initial
state, and that state is a pure function of the env's generator before the reset (both
envs draw their disturbance from ``np_random`` in ``reset`` and hold nothing else across
episodes). The first boundary after each evaluation step takes one.

**What.** ``resume_<c>.zip`` (the SB3 model: networks, targets, Adam moments, ``_n_updates``,
``_episode_num``, ``num_timesteps``, ``_last_obs``), ``buffer_<c>.npz`` (the replay buffer's
filled rows only, with ``pos`` and ``full``) and ``state_<c>.pkl``: the python ``random``
state, the global ``np.random`` state (buffer sampling and ``NormalActionNoise`` draw from
it), torch's CPU generator, the action space's generator (uniform actions before
``learning_starts``) and the env generator's state before the reset that began the
in-flight episode. A resumed run replays that reset and checks that it gives the stored
``_last_obs`` bit for bit.

**Commit.** The three files are written atomically (each through a temporary file), then
the marker ``checkpoint_<c>.json``: their sizes and SHA-256, and the length and SHA-256 of
``evaluations.csv`` and ``train_episodes.csv`` at that instant (every row a resumed run
would not regenerate is already in them). A checkpoint is complete when its marker parses
and every hash matches; otherwise the previous complete one is used, with a warning naming
the damaged file. Resuming cuts both CSV files back to the lengths in the marker.
"""

from __future__ import annotations

import json
import logging
import pickle
from dataclasses import dataclass
from typing import Any

from sweep.ledger import faults
from sweep.ledger.rundir import RunDir, atomic_write_bytes, atomic_write_text, sha256

log = logging.getLogger("sweep.train")

CSV_FILES = ("evaluations.csv", "train_episodes.csv")


def commit_files(run: RunDir, step: int, files: dict[str, bytes], info: dict[str, Any]) -> None:
    """Write a resume checkpoint's files (name → bytes), then its marker with their hashes
    and those of the CSV files (the marker, written last, commits the checkpoint)."""
    manifest: dict[str, Any] = {"step": step, **info, "files": {}, "csv": {}}
    for name, data in files.items():
        atomic_write_bytes(run.checkpoints / name, data)
        manifest["files"][name] = {"bytes": len(data), "sha256": sha256(data)}
    for name in CSV_FILES:
        path = run.path / name
        data = path.read_bytes() if path.exists() else b""
        manifest["csv"][name] = {"bytes": len(data), "sha256": sha256(data)}
    atomic_write_text(run.marker(step), json.dumps(manifest, indent=1) + "\n")
    faults.hit("commit")
    run.mark_checkpoint(step, info.get("wall_time", 0.0))


@dataclass
class Resume:
    """A complete resume checkpoint: its marker and the bytes of its files."""

    step: int
    manifest: dict[str, Any]
    model: bytes
    buffer: bytes
    state: dict[str, Any]


def _verify(run: RunDir, step: int) -> Resume | None:
    marker = run.marker(step)
    try:
        manifest = json.loads(marker.read_text())
        files, csvs = manifest["files"], manifest["csv"]
        if int(manifest["step"]) != step:
            raise ValueError(f"it names step {manifest['step']}")
    except (OSError, ValueError, KeyError, TypeError) as err:
        log.warning("%s is unreadable (%s); using the previous complete checkpoint", marker, err)
        return None
    blobs = {}
    for name, meta in files.items():
        path = run.checkpoints / name
        data = path.read_bytes() if path.exists() else None
        if data is None or len(data) != meta["bytes"] or sha256(data) != meta["sha256"]:
            what = "missing" if data is None else "damaged (size or SHA-256 differ)"
            log.warning("%s is %s; using the previous complete checkpoint", path, what)
            return None
        blobs[name] = data
    for name, meta in csvs.items():
        path = run.path / name
        data = path.read_bytes() if path.exists() else b""
        if len(data) < meta["bytes"] or sha256(data[: meta["bytes"]]) != meta["sha256"]:
            log.warning(
                "%s lost rows written before checkpoint %d; using the previous one", path, step
            )
            return None
    try:
        state = pickle.loads(blobs[run.resume_state(step).name])
    except Exception as err:
        log.warning("%s is unreadable (%s)", run.resume_state(step), err)
        return None
    return Resume(
        step,
        manifest,
        blobs[run.resume_model(step).name],
        blobs[run.replay_buffer(step).name],
        state,
    )


def latest_resume(run: RunDir, at_most: int | None = None) -> Resume | None:
    """The latest complete resume checkpoint (at step ≤ ``at_most`` if given), or None."""
    for step in sorted(run.marked_steps(), reverse=True):
        if at_most is not None and step > at_most:
            continue
        found = _verify(run, step)
        if found is not None:
            return found
    return None


def cut_csvs(run: RunDir, manifest: dict[str, Any]) -> None:
    """Cut the CSV files back to their lengths at the checkpoint (rows after it are redone)."""
    for name, meta in manifest["csv"].items():
        path = run.path / name
        if meta["bytes"] == 0:
            path.unlink(missing_ok=True)
            continue
        data = path.read_bytes()
        if not data.endswith(b"\n"):
            log.warning(
                "%s ends with a half row; cut back with the rows after the checkpoint", path
            )
        if len(data) != meta["bytes"]:
            atomic_write_bytes(path, data[: meta["bytes"]])


def prune(run: RunDir, keep: set[int]) -> None:
    """Delete the resume checkpoints whose steps are not in ``keep`` (marker first)."""
    for step in run.marked_steps() | run.resume_steps():
        if step in keep:
            continue
        run.marker(step).unlink(missing_ok=True)
        for path in (run.resume_model(step), run.replay_buffer(step), run.resume_state(step)):
            path.unlink(missing_ok=True)
