"""Every rule of the ledger for both engines (issue 9's probes, run against ``engine=sb3``
and ``engine=population``): a second launch is refused naming the holder and no row is
duplicated; SIGTERM leaves ``interrupted`` and a relaunch resumes exactly; a relaunch
that asks for another run is refused and a larger budget extends exactly; damaged
checkpoints fall back; bad engine values exit 2 with one line."""

import json
import os
import platform
import shutil
import signal
import subprocess
import sys
import time

import pytest

from sweep import launch
from tests.conftest import ROOT
from tests.faults import harness

ENGINES = harness.ENGINES
#: The fast tier (make test) runs one copy of each rule per engine; these run in the slow
#: tier (make test-full) because a fast test already holds the same rule: SB3's in
#: test_identity and test_corruption, SIGTERM in both engines' fast kill tests.
SLOW = pytest.mark.slow
# 1500 steps, a checkpoint every 100: A still trains when B has started (B is refused within
# its start-up, a few seconds; A holds the lock for ≥ 20 s on a busy 2-core host)
LONG = tuple("total_steps=1500" if a.startswith("total_steps=") else a for a in harness.SHORT)
TINY = (*harness.SHORT[:5], "scale.eval_every=100", "progress=off", "seed=2")
#: (engine, agent) pairs: both engines train TD3; SAC (engine=sb3 only) in the slow tier,
#: its fast copy of the ledger's rules being test_kills' SAC kill.
CASES = [
    *[(engine, "td3") for engine in ENGINES],
    pytest.param("sb3", "sac", marks=SLOW, id="sb3-sac"),
]


def _ref(request, engine):
    return request.getfixturevalue("short_ref" if engine == "sb3" else "short_population_ref")


def _popen(args, runs, engine):
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    env.pop("SWEEP_FAULT", None)
    argv = harness.engine_args(args, engine)
    return subprocess.Popen(
        [sys.executable, "-m", "sweep.launch", *argv, f"runs_dir={runs}"],
        cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


def _wait_for(pattern, root, deadline):
    while time.time() < deadline:
        found = list(root.rglob(pattern))
        if found:
            return found[0]
        time.sleep(0.05)
    raise AssertionError(f"no {pattern} under {root}")


@pytest.mark.parametrize("engine, agent", CASES)
def test_second_launch_exits_naming_the_holder_and_no_row_is_duplicated(tmp_path, engine, agent):
    args = harness.with_agent(LONG, agent)
    a = _popen(args, tmp_path, engine)
    deadline = time.time() + 600
    lock = _wait_for(".lock", tmp_path, deadline)
    t0 = time.monotonic()
    b = harness.launch(args, tmp_path, engine=engine)
    assert b.returncode == 3 and time.monotonic() - t0 < 60, b.stderr[-2000:]
    assert f"pid={a.pid}" in b.stderr and f"host={platform.node()}" in b.stderr
    assert "Traceback" not in b.stderr and len(b.stderr.strip().splitlines()) == 1
    assert a.wait(timeout=900) == 0, a.stderr.read()[-3000:]
    d = lock.parent
    ev = harness.rows(d / "evaluations.csv")
    keys = [(r["step"], r["eval_disturbance"], r["episode_seed"]) for r in ev]
    assert len(keys) == len(set(keys)) == 150  # 15 checkpoints × 10 episodes, once each
    steps = [int(r["step"]) for r in harness.rows(d / "train_episodes.csv")]
    assert steps == sorted(set(steps))
    assert json.loads((d / "status.json").read_text())["state"] == "done"


@SLOW
@pytest.mark.parametrize("engine", ENGINES)
def test_sigterm_leaves_interrupted_and_a_relaunch_resumes_exactly(tmp_path, engine, request):
    ref = _ref(request, engine)
    a = _popen(harness.SHORT, tmp_path, engine)
    _wait_for("checkpoint_*.json", tmp_path, time.time() + 600)
    a.send_signal(signal.SIGTERM)
    assert a.wait(timeout=300) == 128 + signal.SIGTERM
    err = a.stderr.read()
    assert "Traceback" not in err, err[-3000:]
    d = harness.folder(tmp_path)
    st = json.loads((d / "status.json").read_text())
    assert st["state"] == "interrupted" and "Interrupted" in st["error"], st
    again = harness.launch(harness.SHORT, tmp_path, engine=engine)
    assert again.returncode == 0, again.stderr[-3000:]
    assert "resume" in again.stdout + again.stderr
    harness.assert_same(harness.ledger(d), ref)


@SLOW
@pytest.mark.parametrize("engine, agent", CASES)
def test_identity_refusal_and_total_steps_extension(tmp_path, engine, agent):
    tiny = harness.with_agent(TINY, agent)
    more = ["total_steps=200", "keep_replay_buffer=true"]
    assert harness.launch(tiny, tmp_path / "x", engine=engine, more=more).returncode == 0
    d = harness.folder(tmp_path / "x")
    before = (d / "status.json").read_text()
    r = harness.launch((*tiny[:4], "scale=quick", *tiny[6:]), tmp_path / "x", engine=engine)
    assert r.returncode == 2, r.stderr[-2000:]
    (line,) = r.stderr.strip().splitlines()
    assert "scale.name=smoke (now quick)" in line and str(d) in line
    assert (d / "status.json").read_text() == before
    longer = harness.launch(tiny, tmp_path / "x", engine=engine, more=["total_steps=400"])
    assert longer.returncode == 0, longer.stderr[-2000:]
    assert "continue to total_steps=400" in longer.stdout + longer.stderr
    ref = harness.launch(tiny, tmp_path / "ref", engine=engine, more=["total_steps=400"])
    assert ref.returncode == 0, ref.stderr[-2000:]
    harness.assert_same(harness.ledger(d), harness.ledger(harness.folder(tmp_path / "ref")))


@SLOW
@pytest.mark.parametrize("engine", ENGINES)
def test_damaged_latest_buffer_falls_back_to_the_previous_checkpoint(tmp_path, engine, request):
    ref = _ref(request, engine)
    r = harness.launch(harness.SHORT, tmp_path, "commit:2", engine=engine)
    assert r.returncode == harness.EXPECTED_RC["KILL"], r.stderr[-2000:]
    d = harness.folder(tmp_path)
    steps = sorted(int(p.stem.split("_")[1]) for p in d.glob("checkpoints/checkpoint_*.json"))
    assert len(steps) == 2
    p = d / f"checkpoints/buffer_{steps[-1]}.npz"
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])
    again = harness.launch(harness.SHORT, tmp_path, engine=engine)
    assert again.returncode == 0, again.stderr[-3000:]
    log = again.stdout + again.stderr
    assert any("WARNING" in ln and str(p) in ln and "damaged" in ln for ln in log.splitlines())
    assert f"from step {steps[0]}" in log
    harness.assert_same(harness.ledger(d), ref)


ENGINE_CASES = [
    (["engine.precision=fp16"], ["engine.precision=fp16", "fp32, bf16"]),
    (["engine.max_population=0"], ["engine.max_population=0", "integer ≥ 1"]),
    (["engine.device=tpu"], ["engine.device=tpu", "auto, cpu, cuda"]),
    (["env=viscous"], ["env=viscous", "engine=sb3"]),
    (["agent=sac"], ["agent=sac", "engine=sb3"]),  # the population engine trains TD3 only
]


@pytest.mark.parametrize("args, needles", ENGINE_CASES, ids=[a[0] for a, _ in ENGINE_CASES])
def test_bad_engine_value_one_line_exit_2_no_folder(tmp_path, capsys, monkeypatch, args, needles):
    monkeypatch.delenv("HYDRA_FULL_ERROR", raising=False)
    runs = tmp_path / "runs"
    with pytest.raises(SystemExit) as stop:
        launch.cli(["-m", "engine=population", *args, "scale=smoke", f"runs_dir={runs}"])
    err = capsys.readouterr().err
    assert stop.value.code == 2, err
    (line,) = err.strip().splitlines()
    assert line.startswith("error: ") and "Traceback" not in err
    for n in needles:
        assert n in line, (n, line)
    assert not runs.exists()


def test_cuda_without_a_cuda_build_says_so_in_one_line(tmp_path, capsys, monkeypatch):
    import torch

    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)  # as on a CPU-only build
    monkeypatch.delenv("HYDRA_FULL_ERROR", raising=False)
    for argv in (["-m", "engine=population"], ["engine=sb3"]):
        with pytest.raises(SystemExit) as stop:
            launch.cli([*argv, "engine.device=cuda", "scale=smoke", f"runs_dir={tmp_path}/r"])
        err = capsys.readouterr().err
        assert stop.value.code == 2, err
        (line,) = err.strip().splitlines()
        assert "engine.device=cuda" in line and "auto, cpu" in line and torch.__version__ in line
    assert not (tmp_path / "r").exists()


FINAL_FILES = ("episodes.csv", "series.csv")


@pytest.mark.parametrize("engine", ENGINES)
def test_folder_written_by_the_previous_layout_resumes_and_draws(tmp_path, engine):
    """A run folder made by main before the layers moved (its config.yaml names
    ``sweep.training.agents.make_td3``), SIGKILLed at step 250: it resumes to exactly the
    run that today's code makes from scratch, and analysis draws it. "Exactly" is bit for
    bit on a host that computes as the folder's host did (an AVX-512 Xeon: the fresh run's
    first rows equal the folder's); elsewhere the same rows within 1e-4 relative
    (:func:`harness.assert_close`)."""
    src = ROOT / "tests/faults/data/main_9d105bd"
    runs = tmp_path / "old"
    shutil.copytree(src, runs)
    (d,) = harness.folders(runs)
    assert "sweep.training.agents.make_td3" in (d / "config.yaml").read_text()
    args = (
        *harness.SHORT[:-1],
        "name=oldmain",
        "final_evals=[{disturbance: smooth, episodes: 4, series: 1}]",
        "seed=3",
    )
    if engine == "population":  # the old folder is an SB3 run; only its identity is checked
        r = harness.launch(args, runs, engine=engine)
        assert r.returncode == 2 and "engine.name=sb3 (now population)" in r.stderr, r.stderr
        return
    kept = harness.rows(d / "evaluations.csv")
    r = harness.launch(args, runs)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "resume" in r.stdout + r.stderr
    assert harness.rows(d / "evaluations.csv")[: len(kept)] == kept  # the old rows untouched
    fresh = harness.launch(args, tmp_path / "new")
    assert fresh.returncode == 0, fresh.stderr[-3000:]
    new = harness.folder(tmp_path / "new")
    finals = [(d / "final/smooth" / n, new / "final/smooth" / n) for n in FINAL_FILES]
    if harness.rows(new / "evaluations.csv")[: len(kept)] == kept:
        # this host computes as the one that wrote the folder did: bit for bit
        harness.assert_same(harness.ledger(d), harness.ledger(new))
        for old, now in finals:
            assert harness.rows(old) == harness.rows(now)
    else:  # another vector unit (the folder was written on AVX-512): the same rows, ≈ 1e-5
        harness.assert_close(harness.ledger(d), harness.ledger(new))
        for old, now in finals:
            harness.assert_rows_close(harness.rows(old), harness.rows(now))
    from analysis.__main__ import main as analysis_main

    assert analysis_main(["--runs", str(runs), "--out", str(tmp_path / "fig")]) == 0
    assert list((tmp_path / "fig").rglob("*.png"))
