"""Signals: SIGINT stops with status ``interrupted``; SLURM's pre-timeout signal under the
submitit launcher leads to a checkpoint, then submitit's requeue, and the requeued job
resumes exactly."""

import json
import os
import subprocess
import sys

import pytest

from tests.conftest import ROOT
from tests.faults import harness


def under_submitit(args, runs, fault: str, engine: str = "sb3") -> subprocess.CompletedProcess:
    """``sweep.launch args`` under the stand-in for submitit's handler, with ``fault``."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1", "SWEEP_FAULT": fault}
    argv = harness.engine_args([*args, f"runs_dir={runs}"], engine)
    return subprocess.run(
        [sys.executable, "-m", "tests.faults.fake_submitit", *argv],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=900,
    )  # fmt: skip


def test_pre_timeout_signal_checkpoints_then_requeues(tmp_path, short_ref):
    r = under_submitit(harness.SHORT, tmp_path, "step:150:USR2")
    assert r.returncode == 255, r.stderr[-2000:]  # submitit's sys.exit(-1)
    assert (tmp_path / "requeued").read_text() == "SIGUSR2"
    d = harness.folder(tmp_path)
    st = json.loads((d / "status.json").read_text())
    assert st["state"] == "interrupted" and st["requeued"] is True
    marks = sorted(int(p.stem.split("_")[1]) for p in d.glob("checkpoints/checkpoint_*.json"))
    taken = [m for m in marks if 150 <= m < 250]  # the next boundary after the signal
    assert taken and st["steps"] == taken[0], (marks, st)
    again = harness.launch(harness.SHORT, tmp_path)
    assert again.returncode == 0 and f"from step {taken[0]}" in again.stdout + again.stderr
    harness.assert_same(harness.ledger(d), short_ref)


@pytest.mark.parametrize("engine", harness.ENGINES)
def test_pre_timeout_signal_inside_torch_save_still_requeues(tmp_path, engine, request):
    """SLURM's pre-timeout signal while a checkpoint's model is being serialised (the 10th
    write into its buffer: inside ``torch.save``). Passed on at once, submitit's exit would
    unwind through torch's zip writer, which turns it into a RuntimeError: the job would
    fail instead of being requeued. Deferred, the run (every member of a population)
    checkpoints at its next rollout start, then submitit's handler requeues and exits; the
    requeued launch resumes exactly."""
    ref = request.getfixturevalue("short_ref" if engine == "sb3" else "short_population_ref")
    r = under_submitit(harness.SHORT, tmp_path, "save:10:USR2", engine)
    assert r.returncode == 255, r.stderr[-3000:]  # submitit's sys.exit(-1), not a failure
    assert "RuntimeError" not in r.stderr, r.stderr[-3000:]
    assert (tmp_path / "requeued").read_text() == "SIGUSR2"
    d = harness.folder(tmp_path)
    st = json.loads((d / "status.json").read_text())
    assert st["state"] == "interrupted" and st["requeued"] is True, st
    marks = sorted(int(p.stem.split("_")[1]) for p in d.glob("checkpoints/checkpoint_*.json"))
    assert marks and marks[0] >= 100 and st["steps"] == marks[-1], (marks, st)
    again = harness.launch(harness.SHORT, tmp_path, engine=engine)
    log = again.stdout + again.stderr
    assert again.returncode == 0 and f"from step {marks[-1]}" in log, log[-3000:]
    harness.assert_same(harness.ledger(d), ref)


@pytest.mark.parametrize("engine", harness.ENGINES)
def test_pre_timeout_signal_after_the_last_rollout_start_requeues_before_the_finals(
    tmp_path, engine, request
):
    """SLURM's pre-timeout signal during the last checkpoint's evaluation (at the last
    step: no rollout start follows). The run writes ``model.zip`` and records the end of
    training, then requeues instead of starting the final evaluations, which could run
    into the time limit; the requeued launch runs the finals only and matches an
    uninterrupted run."""
    ref = request.getfixturevalue("short_ref" if engine == "sb3" else "short_population_ref")
    last_eval = len({(r["step"], r["eval_disturbance"]) for r in ref["evaluations"]})
    args = (*harness.SHORT, "final_evals=[{disturbance: smooth, episodes: 2}]")
    r = under_submitit(args, tmp_path, f"eval:{last_eval}:USR2", engine)
    assert r.returncode == 255, r.stderr[-3000:]  # submitit's sys.exit(-1)
    assert (tmp_path / "requeued").read_text() == "SIGUSR2"
    d = harness.folder(tmp_path)
    st = json.loads((d / "status.json").read_text())
    total = ref["status"]["steps"]
    assert st["state"] == "interrupted" and st["requeued"] is True, st
    assert st["phase"] == "finals" and st["steps"] == total, st
    assert (d / "model.zip").exists() and not list(d.glob("final/*/episodes.csv"))
    again = harness.launch(args, tmp_path, engine=engine)
    assert again.returncode == 0, (again.stdout + again.stderr)[-3000:]
    harness.assert_same(harness.ledger(d), ref)
    assert list(d.glob("final/*/episodes.csv"))


@pytest.mark.slow
def test_sigint_interrupts_and_resumes(tmp_path, short_ref):
    d, _ = harness.kill_case(harness.SHORT, tmp_path, "step:250:INT")
    harness.assert_same(harness.ledger(d), short_ref)


#: A run's cleanup after SLURM's pre-timeout signal, with submitit's handler stood in for:
#: it requeues (here: a SIGTERM to this process 50 ms later, as SLURM sends one to the job
#: step at the requeue) and exits; the cleanup (writing the last rows and ``status.json``)
#: takes longer than that.
AFTER_REQUEUE = r"""
import os, signal, sys, threading, time
from sweep.ledger.signals import stop_on_signals

def submitit_requeue(signum, frame):
    threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGTERM)).start()
    sys.exit(-1)

signal.signal(signal.SIGUSR2, submitit_requeue)
with stop_on_signals():
    try:
        os.kill(os.getpid(), signal.SIGUSR2)
        time.sleep(10)
    except SystemExit:
        time.sleep(0.5)
        print("cleanup done", flush=True)
        raise
"""

#: A Ctrl-C, then the scheduler's SIGTERM 50 ms later, during the cleanup.
AFTER_CTRL_C = r"""
import os, signal, threading, time
from sweep.ledger.signals import Interrupted, stop_on_signals

with stop_on_signals():
    try:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(10)
    except Interrupted:
        threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGTERM)).start()
        time.sleep(0.5)
        print("cleanup done", flush=True)
"""


@pytest.mark.parametrize(("script", "rc"), [(AFTER_REQUEUE, 255), (AFTER_CTRL_C, 0)])
def test_a_second_signal_does_not_cut_the_cleanup(script, rc):
    """The SIGTERM that follows a requeue (or a Ctrl-C) lands while the run writes its last
    rows and ``status.json``: it is ignored, and the cleanup ends."""
    r = subprocess.run(
        [sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=60
    )
    assert "cleanup done" in r.stdout, r.stderr[-2000:]
    assert r.returncode == rc, r.stderr[-2000:]


#: SIGTERM while ``torch.save`` writes: torch's zip writer ends with its own error, whose
#: context is the signal's exception
IN_TORCH_SAVE = r"""
import io, os, signal, torch
from sweep.ledger.signals import Interrupted, as_interrupted, stop_on_signals

class Buffer(io.BytesIO):
    writes = 0
    def write(self, b):
        Buffer.writes += 1
        if Buffer.writes == 3:
            os.kill(os.getpid(), signal.SIGTERM)
        return super().write(b)

with stop_on_signals():
    try:
        torch.save({"w": torch.zeros(100)}, Buffer())
    except BaseException as exc:
        found = as_interrupted(exc)
        print(type(exc).__name__, type(found).__name__, found.signum == signal.SIGTERM)
print(as_interrupted(RuntimeError("no signal")), as_interrupted(Interrupted(signal.SIGINT)).signum)
"""


def test_a_signal_that_a_library_turned_into_another_error_is_still_found():
    r = subprocess.run(
        [sys.executable, "-c", IN_TORCH_SAVE], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.split() == ["RuntimeError", "Interrupted", "True", "None", "2"], r.stdout
