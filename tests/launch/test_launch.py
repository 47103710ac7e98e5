"""The launcher end to end: sweeps, run folders, seed ranges, bad input, resume, baselines."""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from sweep.base.config_errors import ConfigError
from sweep.launch import expand_ranges, hoist_multirun
from tests.conftest import ROOT, launch

SMOKE = (
    "env=wagner",
    "disturbance=smooth",
    "obs=pressure",
    "memory=2",
    "scale=smoke",
    "progress=log",
)
RUN_FILES = (
    "config.yaml",
    "command.txt",
    "status.json",
    "evaluations.csv",
    "train_episodes.csv",
    "model.zip",
    "checkpoints",
)
EVAL_HEADER = [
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
]


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def seed_dirs(root):
    return sorted(p for p in root.rglob("seed_*") if p.is_dir())


#: the three-seed sweep at half the smoke budget (the files and rows are what is checked)
HALF = (*SMOKE, "total_steps=400", "scale.eval_every=200")


def test_smoke_sweep_three_seeds_and_skip_on_relaunch(runs):
    r = launch(*HALF, f"runs_dir={runs}", "-m", "seed=0-2")
    assert r.returncode == 0, r.stderr[-3000:]
    dirs = seed_dirs(runs)
    assert [d.name for d in dirs] == ["seed_0", "seed_1", "seed_2"]
    assert {d.parent.name for d in dirs} == {"wagner__smooth__pressure__m2__td3"}
    for d in dirs:
        for f in RUN_FILES:
            assert (d / f).exists(), (d, f)
        ev = rows(d / "evaluations.csv")
        assert list(ev[0]) == EVAL_HEADER
        steps = sorted({int(e["step"]) for e in ev})
        assert steps == [200, 400] and len(ev) == 20
        assert {e["episode_seed"] for e in ev} == {str(1_000_000 + i) for i in range(10)}
        st = json.loads((d / "status.json").read_text())
        assert st["state"] == "done" and st["steps"] == 400
        assert {"numpy", "torch", "stable_baselines3"} <= set(st["versions"])
        cfg = (d / "config.yaml").read_text()
        assert "cell:" in cfg and "obs: pressure" in cfg
        assert "sweep.launch" in (d / "command.txt").read_text()
        assert len(rows(d / "train_episodes.csv")) > 0
    files = ("evaluations.csv", "train_episodes.csv", "status.json", "model.zip")
    before = {(d, f): (d / f).read_bytes() for d in dirs for f in files}
    r = launch(*HALF, f"runs_dir={runs}", "-m", "seed=0-2")
    assert r.returncode == 0 and "skip" in r.stdout + r.stderr
    # skipped, not retrained: no file of a finished run changes (status included)
    assert all((d / f).read_bytes() == before[d, f] for d in dirs for f in files)


@pytest.mark.parametrize(
    "seed_arg, expected",
    [
        ("seed=0-9", list(range(10))),
        ("seed=3", [3]),
        ("seed=0,4", [0, 4]),
        ("seed=range(0,3)", [0, 1, 2]),
    ],
)
def test_seed_arguments_give_the_jobs_hydra_would(runs, seed_arg, expected):
    r = launch("agent=none", "scale=smoke", "final_evals=[]", f"runs_dir={runs}", "-m", seed_arg)
    assert r.returncode == 0, r.stderr[-2000:]
    assert sorted(int(d.name.split("_")[1]) for d in seed_dirs(runs)) == expected


def test_expand_ranges_unit():
    assert expand_ranges(["seed=0-9"]) == ["seed=range(0,10)"]
    assert expand_ranges(["seed=0-2,7"]) == ["seed=0,1,2,7"]
    for keep in ("seed=3", "seed=0,4", "seed=range(0,3)", "name=2026-12-13", "runs_dir=a-b"):
        assert expand_ranges([keep]) == [keep]
    assert hoist_multirun(["env=viscous", "-m", "seed=0-9"]) == ["-m", "env=viscous", "seed=0-9"]
    with pytest.raises(ConfigError, match="empty"):
        expand_ranges(["seed=9-0"])
    with pytest.raises(ConfigError, match="malformed"):
        expand_ranges(["seed=1-x"])


@pytest.mark.parametrize(
    "args, needles",
    [
        (("-m", "seed=9-0"), ["'9-0'", "A ≤ B"]),
        (("-m", "seed=1-x"), ["'1-x'", "seed=A-B"]),
        (("obs=presure",), ["presure", "no_wake", "pressure", "full_wake"]),
        (("env=wagner", "disturbance=two_pulses"), ["two_pulses", "env=viscous", "env=wagner"]),
        (("env=wagner", "agent=pid"), ["pid", "lqg", "td3"]),
        (("memory=0",), ["memory", "0"]),
    ],
)
def test_bad_arguments_fail_before_training(runs, args, needles):
    r = launch(*args, "scale=smoke", f"runs_dir={runs}")
    assert r.returncode != 0
    text = r.stdout + r.stderr
    for n in needles:
        assert n in text, (n, text[-2000:])
    assert not list(runs.rglob("evaluations.csv"))
    assert not list(runs.rglob("model.zip"))


def _eval_key(rs):
    return [(r["step"], r["eval_disturbance"], r["episode_seed"]) for r in rs]


@pytest.mark.slow  # the fast tier's kill tests compare two processes of one seed exactly
def test_same_seed_twice_gives_identical_evaluations(tmp_path):
    out = []
    for i in range(2):
        r = launch(*SMOKE, f"runs_dir={tmp_path / str(i)}", "seed=5")
        assert r.returncode == 0, r.stderr[-2000:]
        (d,) = seed_dirs(tmp_path / str(i))
        out.append(
            [
                {k: v for k, v in row.items() if k != "wall_time"}
                for row in rows(d / "evaluations.csv")
            ]
        )
    assert out[0] == out[1] and len(out[0]) == 20
    assert len({r["return"] for r in out[0]}) > 1


@pytest.mark.slow  # tests/faults holds the same rule (kills at every write) in the fast tier
def test_interrupted_run_resumes_without_lost_or_duplicated_rows(tmp_path):
    common = (*SMOKE, "total_steps=1200", "seed=1")
    ref = launch(*common, f"runs_dir={tmp_path / 'ref'}")
    assert ref.returncode == 0, ref.stderr[-2000:]
    (ref_dir,) = seed_dirs(tmp_path / "ref")
    # Launch, and kill -9 as soon as the first resume checkpoint is committed.
    runs = tmp_path / "int"
    proc = subprocess.Popen(
        [sys.executable, "-m", "sweep.launch", *common, f"runs_dir={runs}"],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if list(runs.rglob("checkpoints/checkpoint_*.json")):
            break
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    (d,) = seed_dirs(runs)
    assert json.loads((d / "status.json").read_text())["state"] == "running"
    assert {r["step"] for r in rows(d / "evaluations.csv")} <= {"400", "800"}
    r = launch(*common, f"runs_dir={runs}")
    assert r.returncode == 0, r.stderr[-2000:]
    assert "resume" in r.stdout + r.stderr
    assert _eval_key(rows(d / "evaluations.csv")) == _eval_key(rows(ref_dir / "evaluations.csv"))
    st = json.loads((d / "status.json").read_text())
    assert st["state"] == "done" and st["steps"] == 1200 and st["launches"] == 2
    train = rows(d / "train_episodes.csv")
    assert [int(t["episode"]) for t in train] == list(range(1, len(train) + 1))


@pytest.mark.parametrize(
    "agent", [("agent=lqg",), ("agent=none",), ("agent=proportional", "agent.gain=0.5")]
)
def test_baselines_write_the_same_files(runs, agent):
    r = launch("env=wagner", "disturbance=mixed", f"runs_dir={runs}", *agent)
    assert r.returncode == 0, r.stderr[-2000:]
    (d,) = seed_dirs(runs)
    label = "proportional-0.5" if len(agent) == 2 else agent[0].split("=")[1]
    assert d.parent.name == f"wagner__mixed__no_wake__m1__{label}"
    ev = rows(d / "evaluations.csv")
    assert list(ev[0]) == EVAL_HEADER
    assert {e["eval_disturbance"] for e in ev} == {"smooth", "impulsive"} and len(ev) == 20
    assert json.loads((d / "status.json").read_text())["state"] == "done"


def test_evaluate_trained_run_and_baseline(runs):
    assert launch(*SMOKE, f"runs_dir={runs}", "total_steps=400").returncode == 0
    assert launch("agent=lqg", f"runs_dir={runs}").returncode == 0
    td3, lqg = (next(p for p in seed_dirs(runs) if a in str(p)) for a in ("__td3", "__lqg"))
    r = launch(f"run={lqg}", "disturbance=impulsive", "episodes=1000", module="sweep.evaluate")
    assert r.returncode == 0, r.stderr
    ep = rows(lqg / "final/impulsive/episodes.csv")
    assert len(ep) == 1000 and ep[0]["episode_seed"] == "2000000"
    series = rows(lqg / "final/impulsive/series.csv")
    assert {s["seed"] for s in series} == {"2000000", "2000001", "2000002"}
    assert {"t", "h_ddot", "alpha_ddot", "alpha", "alpha_dot", "c_L"} <= set(series[0])
    r = launch(
        f"run={td3}", "disturbance=smooth", "episodes=20", "checkpoint=400", module="sweep.evaluate"
    )
    assert r.returncode == 0, r.stderr
    meta = json.loads((td3 / "final/smooth/meta.json").read_text())
    assert meta["checkpoint_step"] == 400 and meta["terminate_on_lift"] is False
    assert len(rows(td3 / "final/smooth/episodes.csv")) == 20
    bad = launch(f"run={td3}", "checkpoint=123", module="sweep.evaluate")
    assert bad.returncode == 2 and "no checkpoint at step 123" in bad.stderr


def test_joblib_runs_two_seeds_in_parallel(runs):
    r = launch(
        *SMOKE, "total_steps=400", f"runs_dir={runs}", "launcher=joblib", "hydra.launcher.n_jobs=2",
        "-m", "seed=0,1",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr[-2000:]
    st = [json.loads((d / "status.json").read_text()) for d in seed_dirs(runs)]
    assert st[0]["pid"] != st[1]["pid"]
    # Both ran at once: each started before the other finished.
    assert st[0]["launched_unix"] < st[1]["finished_unix"]
    assert st[1]["launched_unix"] < st[0]["finished_unix"]


def test_slurm_code_path_with_submitit_local(runs, tmp_path):
    """Through submitit's local executor each job writes exactly the rows the default
    launcher writes for it (wall times aside), and submitit's own folder is there."""
    r = launch("agent=lqg", f"runs_dir={runs}", "launcher=slurm_local", "-m", "seed=0,1")
    assert r.returncode == 0, r.stderr[-2000:]
    assert list((runs / "default" / ".submitit").iterdir())
    ref = tmp_path / "default_launcher"
    r = launch("agent=lqg", f"runs_dir={ref}", "-m", "seed=0,1")
    assert r.returncode == 0, r.stderr[-2000:]
    got, want = seed_dirs(runs), seed_dirs(ref)
    assert [d.relative_to(runs) for d in got] == [d.relative_to(ref) for d in want]
    assert len(got) == 2
    for d, e in zip(got, want, strict=True):
        assert json.loads((d / "status.json").read_text())["state"] == "done"
        ev = [
            {k: v for k, v in row.items() if k != "wall_time"}
            for row in rows(d / "evaluations.csv")
        ]
        ref_ev = [
            {k: v for k, v in row.items() if k != "wall_time"}
            for row in rows(e / "evaluations.csv")
        ]
        assert ev and ev == ref_ev, d
