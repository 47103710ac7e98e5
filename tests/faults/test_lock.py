"""Acceptance 1: one writer per run folder."""

import csv
import json
import os
import platform
import signal
import subprocess
import sys
import threading
import time

import pytest

from sweep.ledger.lock import LockHeld, RunLock
from tests.conftest import ROOT
from tests.faults import harness


def _write_lock(folder, **info):
    folder.mkdir(parents=True, exist_ok=True)
    body = {"host": "node-b", "pid": 4242, "since": "2026-01-01T00:00:00+00:00", "token": "t"}
    (folder / ".lock").write_text(json.dumps(body | info))
    return folder / ".lock"


def test_live_holder_refuses_at_once_naming_it(tmp_path):
    with RunLock(tmp_path) as held:
        t0 = time.monotonic()
        with pytest.raises(LockHeld) as err:
            RunLock(tmp_path).acquire()
        assert time.monotonic() - t0 < 2
        assert f"host={platform.node()}" in str(err.value)
        assert f"pid={os.getpid()}" in str(err.value) and "since " in str(err.value)
        assert held.owned()
    assert not (tmp_path / ".lock").exists()


def test_waiter_gets_the_lock_when_the_holder_lets_go(tmp_path):
    holder = RunLock(tmp_path).acquire()
    threading.Timer(1.0, holder.release).start()
    t0 = time.monotonic()
    with RunLock(tmp_path, wait_s=30) as lock:
        assert lock.owned() and 0.8 < time.monotonic() - t0 < 20


def test_dead_pid_on_this_host_is_stale(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True
    )
    _write_lock(tmp_path, host=platform.node(), pid=int(proc.stdout))
    with RunLock(tmp_path) as lock:
        assert lock.owned()


def test_other_host_judged_by_the_heartbeat_age_on_the_file_systems_clock(tmp_path):
    path = _write_lock(tmp_path)  # a live-looking holder on another node: fresh heartbeat
    with pytest.raises(LockHeld, match="host=node-b pid=4242"):
        RunLock(tmp_path, stale_s=60).acquire()
    old = os.stat(path).st_mtime - 120  # its node died two minutes ago
    os.utime(path, (old, old))
    with RunLock(tmp_path, stale_s=60) as lock:
        assert lock.owned()


def test_earlier_incarnation_of_the_same_slurm_job_is_stale(tmp_path, monkeypatch):
    monkeypatch.setenv("SLURM_JOB_ID", "777")
    monkeypatch.delenv("SLURM_ARRAY_JOB_ID", raising=False)
    monkeypatch.setenv("SLURM_ARRAY_TASK_ID", "3")
    _write_lock(tmp_path, slurm_job="777_3")  # requeued onto another node at once
    with RunLock(tmp_path) as lock:
        assert lock.owned()


def test_heartbeat_refreshes_the_lock(tmp_path):
    with RunLock(tmp_path, heartbeat_s=0.2) as lock:
        first = os.stat(lock.path).st_mtime
        old = first - 100
        os.utime(lock.path, (old, old))
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and os.stat(lock.path).st_mtime < old + 50:
            time.sleep(0.1)
        assert os.stat(lock.path).st_mtime > old + 50


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


# 3000 steps, a checkpoint every 100: A still trains when B has started (smoke nets are fast)
LONG = tuple("total_steps=3000" if a.startswith("total_steps=") else a for a in harness.SHORT)


@pytest.mark.slow  # test_engines runs the same refusal for both engines in the fast tier
def test_two_launches_one_trains_the_other_exits_naming_the_holder(tmp_path):
    """Launch A; B exits non-zero within seconds naming A; SIGKILL A; C resumes and ends."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    env.pop("SWEEP_FAULT", None)
    a = subprocess.Popen(
        [sys.executable, "-m", "sweep.launch", *LONG, f"runs_dir={tmp_path}"],
        cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    deadline = time.time() + 300
    lock = None
    while time.time() < deadline and lock is None:
        found = list(tmp_path.rglob(".lock"))
        lock = found[0] if found else None
        time.sleep(0.05)
    assert lock is not None
    t0 = time.monotonic()
    b = harness.launch(LONG, tmp_path)
    assert b.returncode == 3 and time.monotonic() - t0 < 60, b.stderr[-2000:]
    assert f"pid={a.pid}" in b.stderr and f"host={platform.node()}" in b.stderr
    assert "Traceback" not in b.stderr and len(b.stderr.strip().splitlines()) == 1
    d = lock.parent
    while time.time() < deadline and not list(d.glob("checkpoints/checkpoint_*.json")):
        time.sleep(0.05)
    a.send_signal(signal.SIGKILL)
    a.wait()
    assert lock.exists()  # SIGKILL left it behind ...
    c = harness.launch(LONG, tmp_path)
    assert c.returncode == 0, c.stderr[-3000:]  # ... and it does not block the relaunch
    ev = _rows(d / "evaluations.csv")
    keys = [(r["step"], r["eval_disturbance"], r["episode_seed"]) for r in ev]
    assert len(keys) == len(set(keys)) == 300  # 30 checkpoints × 10 episodes
    steps = [int(r["step"]) for r in _rows(d / "train_episodes.csv")]
    assert steps == sorted(set(steps))
    assert json.loads((d / "status.json").read_text())["state"] == "done"
    assert not lock.exists()


def test_evaluate_respects_the_lock(tmp_path):
    d = tmp_path / "run"
    with RunLock(d):
        (d / "config.yaml").write_text("seed: 0\n")
        r = subprocess.run(
            [sys.executable, "-m", "sweep.evaluate", f"run={d}", "episodes=1"],
            cwd=ROOT, capture_output=True, text=True, timeout=120,
        )  # fmt: skip
    assert r.returncode == 3 and f"pid={os.getpid()}" in r.stderr, r.stderr
