"""One writer per run folder: an exclusive lock file with a heartbeat.

``<run>/.lock`` holds the holder's ``host``, ``pid``, ``since`` (ISO 8601), a random
``token`` and, under SLURM, ``slurm_job`` (job id and array task). It is created with
``O_CREAT | O_EXCL``, atomic on local file systems and on NFS v3 and later. While it
holds the lock, a daemon thread touches the file every ``heartbeat_s`` seconds.

A lock is *stale*, and the next launch breaks it, when

- its holder is on this host and its pid is gone (or belongs to a process started at
  another time: a reused pid);
- its last heartbeat is older than ``stale_s``, measured on the file system's own clock:
  the age is the difference of two mtimes set by the same file server (the lock's and a
  probe file's, touched just now), so clock skew between nodes does not matter;
- it was taken by an earlier incarnation of this same SLURM job (same job and array task
  id): SLURM runs one incarnation at a time, so that one is gone (a requeue on another node).

Breaking renames the stale file to a unique name (only one breaker can) and checks that
it was the stale one before creating a new lock. A second launch of a live cell either
fails at once with :class:`LockHeld` naming the holder, or waits up to ``wait_s`` seconds.
"""

from __future__ import annotations

import json
import logging
import os
import platform
import secrets
import threading
import time
from pathlib import Path
from typing import Any

from sweep.ledger.rundir import now_iso

log = logging.getLogger("sweep.lock")

LOCK_NAME = ".lock"
HEARTBEAT_S = 30.0
STALE_S = 180.0


class LockHeld(RuntimeError):
    """The run folder is held by another live launch."""


def _proc_start(pid: int) -> str | None:
    """Start time of ``pid`` in clock ticks since boot (Linux), to tell reused pids apart."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return stat.rsplit(")", 1)[1].split()[19]


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def slurm_job() -> str | None:
    job = os.environ.get("SLURM_ARRAY_JOB_ID") or os.environ.get("SLURM_JOB_ID")
    if not job:
        return None
    return f"{job}_{os.environ.get('SLURM_ARRAY_TASK_ID', '')}"


class RunLock:
    """``with RunLock(folder, wait_s=0):`` holds ``folder/.lock`` for the block."""

    def __init__(
        self,
        folder: str | os.PathLike,
        wait_s: float = 0.0,
        heartbeat_s: float = HEARTBEAT_S,
        stale_s: float = STALE_S,
    ) -> None:
        self.folder = Path(folder)
        self.path = self.folder / LOCK_NAME
        self.wait_s, self.heartbeat_s, self.stale_s = wait_s, heartbeat_s, stale_s
        self.token = secrets.token_hex(8)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.held = False

    # -- reading a lock ----------------------------------------------------------------------
    def read(self) -> dict[str, Any] | None:
        """The current lock's content and ``age`` (s since its heartbeat), or None."""
        try:
            mtime = self.path.stat().st_mtime
            try:
                info = json.loads(self.path.read_text())
            except ValueError:
                info = {}  # half-written: judged by its age
        except FileNotFoundError:
            return None
        info["age"] = self._fs_now() - mtime
        return info

    def _fs_now(self) -> float:
        """Now on the file system's clock: the mtime of a probe file touched just now."""
        probe = self.folder / f".lock.probe.{platform.node()}.{os.getpid()}"
        try:
            probe.touch()
            return probe.stat().st_mtime
        except OSError:
            return time.time()
        finally:
            probe.unlink(missing_ok=True)

    def stale_reason(self, info: dict[str, Any]) -> str | None:
        """Why the lock ``info`` no longer protects a live writer, or None if it does."""
        if info.get("host") == platform.node() and isinstance(info.get("pid"), int):
            pid = info["pid"]
            if not _pid_alive(pid):
                return f"its process {pid} on this host is gone"
            start = info.get("proc_start")
            if start is not None and _proc_start(pid) not in (None, start):
                return f"pid {pid} now belongs to another process"
        job = slurm_job()
        if job is not None and info.get("slurm_job") == job and info.get("pid") != os.getpid():
            return f"it was taken by an earlier incarnation of SLURM job {job}"
        if info["age"] > self.stale_s:
            return f"its last heartbeat is {info['age']:.0f} s old (> {self.stale_s:.0f} s)"
        return None

    @staticmethod
    def describe(info: dict[str, Any]) -> str:
        return (
            f"host={info.get('host', '?')} pid={info.get('pid', '?')} "
            f"since {info.get('since', '?')} (heartbeat {info.get('age', 0.0):.0f} s ago)"
        )

    # -- taking and giving back ---------------------------------------------------------------
    def _create(self) -> bool:
        self.folder.mkdir(parents=True, exist_ok=True)
        body = {
            "host": platform.node(),
            "pid": os.getpid(),
            "proc_start": _proc_start(os.getpid()),
            "since": now_iso(),
            "token": self.token,
            "slurm_job": slurm_job(),
        }
        try:
            fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            return False
        with os.fdopen(fd, "w") as f:
            f.write(json.dumps(body) + "\n")
            f.flush()
            os.fsync(f.fileno())
        return True

    def _break(self, info: dict[str, Any], reason: str) -> None:
        grave = self.folder / f".lock.stale.{self.token}"
        try:
            os.rename(self.path, grave)
        except FileNotFoundError:
            return  # another launch broke it first
        try:
            taken = json.loads(grave.read_text())
        except (OSError, ValueError):
            taken = {}
        if taken.get("token") != info.get("token"):  # a fresh lock replaced it: give it back
            try:
                os.link(grave, self.path)
            except FileExistsError:
                pass
        else:
            log.warning(
                "%s: broke a stale lock of %s: %s", self.folder, self.describe(info), reason
            )
        grave.unlink(missing_ok=True)

    def acquire(self) -> RunLock:
        deadline = time.monotonic() + self.wait_s
        waited = False
        while True:
            if self._create():
                break
            info = self.read()
            if info is None:
                continue
            if info.get("token") == self.token:
                break
            reason = self.stale_reason(info)
            if reason is not None:
                self._break(info, reason)
                continue
            if time.monotonic() >= deadline:
                hint = "" if waited else "; lock_wait=<seconds> waits for it"
                raise LockHeld(
                    f"{self.folder} is in use by another launch: {self.describe(info)}{hint}"
                )
            if not waited:
                log.info("%s is in use by %s; waiting", self.folder, self.describe(info))
                waited = True
            time.sleep(min(1.0, max(0.05, deadline - time.monotonic())))
        self.held = True
        self._thread = threading.Thread(target=self._beat, name="run-lock", daemon=True)
        self._thread.start()
        return self

    def _beat(self) -> None:
        while not self._stop.wait(self.heartbeat_s):
            try:
                os.utime(self.path, None)
            except OSError as err:
                log.warning("%s: heartbeat failed: %s", self.path, err)

    def owned(self) -> bool:
        """True while the lock file is still this holder's (checked before each commit)."""
        try:
            return json.loads(self.path.read_text()).get("token") == self.token
        except (OSError, ValueError):
            return False

    def release(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        if self.held and self.owned():
            self.path.unlink(missing_ok=True)
        self.held = False

    def __enter__(self) -> RunLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


def holder(folder: str | os.PathLike) -> str | None:
    """A description of the live holder of ``folder``'s lock, or None (no lock or stale)."""
    lock = RunLock(folder)
    if not lock.path.exists():
        return None
    info = lock.read()
    if info is None or lock.stale_reason(info) is not None:
        return None
    return lock.describe(info)
