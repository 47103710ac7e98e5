"""``launcher=slurm`` on a real (one-node) SLURM cluster: job arrays, the time limit's
requeue, ``scancel``, preemption and the lock, each resumed run compared row for row and
tensor for tensor with an uninterrupted one (``tests/faults/harness.py``)."""

import json
import math
import re
import statistics
import subprocess
import sys

import pytest

from tests.conftest import ROOT
from tests.faults import harness
from tests.slurm import cluster
from tests.slurm.conftest import RUN, SEEDS

pytestmark = pytest.mark.slurm


def by_seed(runs) -> dict:
    return {int(d.name.split("_")[1]): d for d in harness.folders(runs)}


def assert_no_duplicate_rows(d) -> None:
    ev = harness.rows(d / "evaluations.csv")
    keys = [(r["step"], r["eval_disturbance"], r["episode_seed"]) for r in ev]
    assert len(keys) == len(set(keys)), "an evaluation row is duplicated"
    episodes = [r["episode"] for r in harness.rows(d / "train_episodes.csv")]
    assert len(episodes) == len(set(episodes)), "a training episode row is duplicated"


def resumed_from(log: str) -> list[int]:
    return [int(s) for s in re.findall(r"resume \S+ from step (\d+)", log)]


def signalled_at(logs: str) -> set[str]:
    """When submitit caught the pre-timeout signal: one time per signal (its logger prints
    each line twice, to the task's stdout and through the job's logging to stderr)."""
    stamp = r"\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3}"
    return {
        re.search(stamp, line).group(0)  # type: ignore[union-attr]
        for line in logs.splitlines()
        if "Caught signal SIGUSR2" in line and re.search(stamp, line)
    }


def status(d) -> dict:
    return json.loads((d / "status.json").read_text())


def test_job_array_equals_the_local_launcher_and_a_second_submission_is_refused(
    tmp_path, local_ref_started, request
):
    runs = tmp_path / "runs"
    args = ["-m", *RUN, "seed=0-2"]
    first = cluster.launch(args, runs)
    # While the array runs, the same sweep again: the lock of a running task refuses it.
    cluster.wait_until(lambda: list(runs.rglob("seed_*/.lock")), 900, "a running task's lock")
    second = subprocess.run(
        [sys.executable, "-m", "sweep.launch", *args, f"runs_dir={runs}", *cluster.LAUNCHER],
        cwd=ROOT, env=cluster.env(), capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    rc, out = cluster.finish(first)
    assert rc == 0, out[-3000:]
    assert second.returncode == 3, second.stdout[-2000:] + second.stderr[-2000:]
    (line,) = second.stderr.strip().splitlines()
    assert re.match(r"error: \S+/seed_\d is in use by another launch: host=\S+ pid=\d+", line)

    sweep = runs / "default"
    job = cluster.array_id(sweep)  # one array: the refused launch submitted nothing
    # the launch returns at the tasks' results; a task's process may still be exiting
    cluster.wait_until(lambda: not cluster.queue(), 900, "the array to leave the queue")
    acct = cluster.accounting(job)
    assert sorted(a["id"] for a in acct) == [f"{job}_{s}" for s in SEEDS], acct
    assert {a["state"] for a in acct} == {"COMPLETED"}, acct
    assert "sacct error" not in out  # accounting answers: submitit sees every state
    local_ref = request.getfixturevalue("local_ref")
    runs_of = by_seed(runs)
    assert sorted(runs_of) == list(SEEDS)
    for seed, d in runs_of.items():
        harness.assert_same(harness.ledger(d), local_ref[seed])


def _launcher(**keys) -> tuple[str, ...]:
    base = dict(a.split("=", 1) for a in cluster.LAUNCHER[1:])
    base.update({f"hydra.launcher.{k}": str(v) for k, v in keys.items()})
    return (cluster.LAUNCHER[0], *(f"{k}={v}" for k, v in base.items()))


def test_time_limit_signals_checkpoints_requeues_and_resumes_exactly(tmp_path, local_ref):
    """A time limit shorter than the run, the pre-timeout signal 45 s before it: SLURM
    signals the task, the run checkpoints, submitit requeues the task (as timed out), and
    the next incarnation resumes; the finished run equals an uninterrupted one.

    The task is submitted with ``timeout_min=10`` and, once its run has a first
    checkpoint, its time limit is cut to one minute past its elapsed time (``scontrol
    update TimeLimit``): the limit then falls during training whatever the host's start-up
    time. Once the task is requeued its limit goes back to 10 minutes (a requeued job keeps
    its limit, and on a loaded host the next incarnation's start-up alone could outlast
    the short one). (submitit counts any signal as a time-out for limits of 10 minutes or
    less.) The run trains for about 100 s, at the speed of the reference runs here."""
    speed = statistics.median(s["status"]["steps_per_s"] for s in local_ref.values())
    steps = min(50_000, max(2_000, 100 * math.ceil(speed * 100 / 100)))
    args = ["-m", *RUN[:-2], f"total_steps={steps}", "progress=off", "seed=5"]
    ref_runs, runs = tmp_path / "ref", tmp_path / "runs"
    ref = subprocess.Popen(  # the uninterrupted run, beside the SLURM job
        [sys.executable, "-m", "sweep.launch", *args, f"runs_dir={ref_runs}"],
        cwd=ROOT, env=cluster.env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    limited = _launcher(timeout_min=10, signal_delay_s=45, max_num_timeout=5)
    first = cluster.launch(args, runs, launcher=limited)
    sweep = runs / "default"
    d = sweep / "wagner__smooth__pressure__m2__td3" / "seed_5"
    with cluster.release_requeued() as released:
        cluster.wait_until(_first_checkpoint(d), 900, "the first checkpoint")
        (task,) = cluster.task_ids(sweep)
        limit = math.ceil(cluster.elapsed_s(task) / 60) + 1
        cluster.run("scontrol", "update", f"JobId={task}", f"TimeLimit={limit}")
        cluster.wait_until(lambda: _status(d).get("requeued"), 900, "the signal's checkpoint")
        cluster.wait_until(lambda: released, 900, "the requeue")
        cluster.run("scontrol", "update", f"JobId={task}", "TimeLimit=10")
        rc, out = cluster.finish(first)
    assert rc == 0, out[-3000:]
    assert ref.wait(timeout=600) == 0, ref.stderr.read()[-3000:]

    logs = cluster.task_logs(sweep)
    assert "Caught signal SIGUSR2" in logs and "this job is timed-out" in logs, logs[-3000:]
    assert re.search(r"Requeued job \S+ \(\d+ remaining timeouts\)", logs), logs[-3000:]
    assert released, "the job was never requeued"
    assert len(signalled_at(logs)) == 1, logs[-3000:]
    starts = resumed_from(logs)
    assert len(starts) == 1 and 0 < starts[0] < steps, (starts, logs[-3000:])
    assert status(d)["launches"] == 2
    assert_no_duplicate_rows(d)
    harness.assert_same(harness.ledger(d), harness.ledger(harness.folder(ref_runs)))


def _status(d) -> dict:
    """``status.json``, or {} while it is not there yet."""
    try:
        return status(d)
    except (OSError, ValueError):
        return {}


def _first_checkpoint(d):
    def seen():
        st = _status(d)
        return st.get("state") == "running" and st.get("steps", 0) >= 100

    return seen


def test_scancel_of_one_array_task_then_the_same_command_resumes_it(tmp_path, local_ref):
    runs = tmp_path / "runs"
    args = ["-m", *RUN, "seed=0-2"]
    first = cluster.launch(args, runs)
    sweep = runs / "default"
    target = sweep / "wagner__smooth__pressure__m2__td3" / "seed_1"
    cluster.wait_until(_first_checkpoint(target), 900, "seed 1's first checkpoint")
    job = cluster.array_id(sweep)
    cluster.run("scancel", f"{job}_1")
    rc, out = cluster.finish(first)
    assert rc != 0 and "CANCELLED" in out, out[-3000:]  # submitit reports the cancelled task
    cluster.wait_until(lambda: not cluster.queue(), 900, "the array to leave the queue")
    states = {a["id"]: a["state"] for a in cluster.accounting(job)}
    assert states[f"{job}_1"].startswith("CANCELLED"), states
    assert states[f"{job}_0"] == states[f"{job}_2"] == "COMPLETED", states
    cut = status(target)
    assert cut["state"] == "interrupted" and 0 < cut["steps"] < 1000, cut

    rc, out = cluster.finish(cluster.launch(args, runs))
    assert rc == 0, out[-3000:]
    logs = cluster.task_logs(sweep)
    assert resumed_from(logs) == [cut["steps"]], logs[-3000:]
    assert len(re.findall(r"skip \S+seed_[02]: done \(1000 steps\)", logs)) == 2, logs[-3000:]
    for seed, d in by_seed(runs).items():
        assert_no_duplicate_rows(d)
        harness.assert_same(harness.ledger(d), local_ref[seed])


def test_scontrol_requeue_of_a_running_task_preempts_and_resumes_exactly(tmp_path, local_ref):
    runs = tmp_path / "runs"
    first = cluster.launch(["-m", *RUN, "seed=2"], runs)
    sweep = runs / "default"
    d = sweep / "wagner__smooth__pressure__m2__td3" / "seed_2"
    with cluster.release_requeued() as released:
        cluster.wait_until(_first_checkpoint(d), 900, "the first checkpoint")
        (task,) = cluster.task_ids(sweep)
        cluster.run("scontrol", "requeue", task)
        rc, out = cluster.finish(first)
    assert rc == 0, out[-3000:]
    assert released, "the task was not requeued"
    logs = cluster.task_logs(sweep)
    assert "stopped by SIGTERM" in logs, logs[-3000:]
    starts = resumed_from(logs)
    assert len(starts) == 1 and 0 < starts[0] < 1000, (starts, logs[-3000:])
    assert status(d)["launches"] == 2
    assert_no_duplicate_rows(d)
    harness.assert_same(harness.ledger(d), local_ref[2])


def test_population_jobs_are_array_tasks_and_requeue_on_the_pre_timeout_signal(tmp_path):
    """``engine=population launcher=slurm hydra.launcher.submitit=slurm``: one array task
    per population (P ≤ 2: seeds 0–1 and seed 2). SLURM's pre-timeout signal (sent here
    with ``scancel --signal=USR2``, as submitit's own tests do) to the first population:
    submitit requeues it (as timed out: its limit is 10 minutes, and submitit counts any
    signal as a time-out for limits of 10 minutes or less, which requeues only a job with a
    ``checkpoint`` method) and both members resume exactly."""
    population = ("engine=population", "engine.threads=1", "engine.max_population=2")
    args = ["-m", *RUN, "seed=0-2", *population]
    ref_runs, runs = tmp_path / "ref", tmp_path / "runs"
    ref = subprocess.Popen(  # the same populations, uninterrupted, in this process tree
        [sys.executable, "-m", "sweep.launch", *args, f"runs_dir={ref_runs}"],
        cwd=ROOT, env=cluster.env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    launcher = (*_launcher(timeout_min=10, signal_delay_s=60), "hydra.launcher.submitit=slurm")
    first = cluster.launch(args, runs, launcher=launcher)
    sweep = runs / "default"
    d0 = sweep / "wagner__smooth__pressure__m2__td3" / "seed_0"
    with cluster.release_requeued() as released:
        cluster.wait_until(_first_checkpoint(d0), 900, "the first population's checkpoint")
        job = cluster.array_id(sweep)
        cluster.run("scancel", "--signal=USR2", f"{job}_0")
        rc, out = cluster.finish(first)
    assert rc == 0, out[-3000:]
    assert ref.wait(timeout=600) == 0, ref.stderr.read()[-3000:]
    cluster.wait_until(lambda: not cluster.queue(), 900, "the array to leave the queue")
    acct = cluster.accounting(job)
    assert sorted(a["id"] for a in acct) == [f"{job}_0", f"{job}_1"], acct
    assert {a["state"] for a in acct} == {"COMPLETED"}, acct
    assert released, "the population was not requeued"
    logs = cluster.task_logs(sweep)
    assert "Caught signal SIGUSR2" in logs and "this job is timed-out" in logs, logs[-3000:]
    assert re.search(r"Requeued job \S+ \(\d+ remaining timeouts\)", logs), logs[-3000:]
    assert len(resumed_from(logs)) >= 1, logs[-3000:]
    members, refs = by_seed(runs), by_seed(ref_runs)
    assert sorted(members) == list(SEEDS)
    assert len({status(members[s])["pid"] for s in (0, 1)}) == 1  # one population, one process
    assert status(members[0])["launches"] >= 2 and status(members[2])["launches"] == 1
    for seed, d in members.items():
        assert_no_duplicate_rows(d)
        harness.assert_same(harness.ledger(d), harness.ledger(refs[seed]))
