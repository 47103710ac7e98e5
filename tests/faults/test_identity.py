"""Acceptance 4: a run folder holds one run; a larger budget continues it exactly."""

import json
import stat
import subprocess
import sys

import pytest

from tests.faults import harness

# 200 steps with learning_starts 200: no gradient step, seconds per launch.
TINY = (*harness.SHORT[:5], "scale.eval_every=100", "progress=off", "seed=2")


def _state(d):
    return json.loads((d / "status.json").read_text()), (d / "config.yaml").read_text()


def test_other_scale_into_the_same_folder_is_refused(tmp_path):
    assert harness.launch(TINY, tmp_path, more=["total_steps=200"]).returncode == 0
    d = harness.folder(tmp_path)
    before = _state(d)
    # acceptance 7: modes follow the umask (0644 files, 0755 folders under 022) ...
    for p in [d, *d.rglob("*")]:
        mode = stat.S_IMODE(p.stat().st_mode)
        assert mode == (0o755 if p.is_dir() else 0o644), (p, oct(mode))
    # ... and a finished smoke run keeps no replay buffer and stays under 1 MB: model.zip
    # of the smoke scale's 64-64 nets (≈ 0.26 MB with targets and Adam moments) and under
    # 100 kB besides
    sizes = {p: p.stat().st_size for p in d.rglob("*") if p.is_file()}
    assert sum(sizes.values()) < 1_000_000, sizes
    assert sum(n for p, n in sizes.items() if p.name != "model.zip") < 100_000
    assert not list(d.glob("checkpoints/*.npz"))
    r = harness.launch((*TINY[:4], "scale=quick", *TINY[6:]), tmp_path)
    assert r.returncode == 2, r.stderr[-2000:]
    (line,) = r.stderr.strip().splitlines()
    assert "scale.name=smoke (now quick)" in line and "total_steps=200 (now 50000)" in line
    assert "name=" in line and "runs_dir=" in line and str(d) in line
    assert _state(d) == before  # still done at 200 steps, config.yaml unchanged
    shorter = harness.launch(TINY, tmp_path, more=["total_steps=100"])
    assert shorter.returncode == 2 and "total_steps=100 is shorter" in shorter.stderr
    longer = harness.launch(TINY, tmp_path, more=["total_steps=300"])
    assert longer.returncode == 2 and "keep_replay_buffer=true" in longer.stderr
    assert _state(d) == before


@pytest.mark.slow
def test_larger_total_steps_continues_to_exactly_the_longer_run(tmp_path):
    longer = ["total_steps=400"]
    ref = harness.launch(TINY, tmp_path / "ref", more=longer)
    assert ref.returncode == 0, ref.stderr[-2000:]
    runs = tmp_path / "ext"
    first = harness.launch(TINY, runs, more=["total_steps=300", "keep_replay_buffer=true"])
    assert first.returncode == 0, first.stderr[-2000:]
    d = harness.folder(runs)
    assert list(d.glob("checkpoints/buffer_*.npz"))  # kept to allow the continuation
    r = harness.launch(TINY, runs, more=longer)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "continue to total_steps=400" in r.stdout + r.stderr
    harness.assert_same(harness.ledger(d), harness.ledger(harness.folder(tmp_path / "ref")))
    status, config = _state(d)
    assert status["total_steps"] == 400 and "total_steps: 400" in config
    assert "keep_replay_buffer: false" in config and not list(d.glob("checkpoints/buffer_*"))


def test_an_extension_keeps_the_earlier_budgets_final_evaluations(tmp_path):
    """The final evaluations of the shorter budget move to ``final@<steps>/`` instead of
    going (docs/run-folder.md); ``sweep.evaluate checkpoint=<steps>`` of a kept policy
    below the budget writes there too and gives the same episodes again."""
    finals = "final_evals=[{disturbance: smooth, episodes: 2, series: 0}]"
    keep = ["keep_replay_buffer=true", "keep_every=100", finals]
    first = harness.launch(TINY, tmp_path, more=["total_steps=300", *keep])
    assert first.returncode == 0, first.stderr[-2000:]
    d = harness.folder(tmp_path)
    before = (d / "final" / "smooth" / "episodes.csv").read_text()
    r = harness.launch(TINY, tmp_path, more=["total_steps=400", *keep])
    assert r.returncode == 0, r.stderr[-2000:]
    kept = d / "final@300" / "smooth"
    assert (kept / "episodes.csv").read_text() == before
    assert json.loads((kept / "meta.json").read_text())["checkpoint_step"] == 300
    assert json.loads((d / "final/smooth/meta.json").read_text())["checkpoint_step"] == 400
    assert (d / "checkpoints" / "model_300.zip").exists()
    # the kept policy evaluated again lands beside the kept table, never in final/
    (kept / "episodes.csv").unlink()
    args = [f"run={d}", "disturbance=smooth", "episodes=2", "series=0", "checkpoint=300"]
    ev = subprocess.run(
        [sys.executable, "-m", "sweep.evaluate", *args],
        cwd=harness.ROOT,
        capture_output=True,
        text=True,
    )
    assert ev.returncode == 0, ev.stderr[-2000:]
    assert (kept / "episodes.csv").read_text() == before
    assert json.loads((d / "final/smooth/meta.json").read_text())["checkpoint_step"] == 400


@pytest.mark.parametrize("engine", harness.ENGINES)
def test_a_kill_right_after_an_extension_starts_still_trains_to_the_new_budget(tmp_path, engine):
    """Killed between the extension's status write and its first checkpoint (here: half-way
    through writing config.yaml, the write after status.json), the relaunch trains to the
    new budget: the old budget's phase "finals" must not make it evaluate the shorter
    policy as the new budget's final."""
    finals = "final_evals=[{disturbance: smooth, episodes: 2, series: 0}]"
    keep = ["keep_replay_buffer=true", "keep_every=100", finals]
    first = harness.launch(TINY, tmp_path, engine=engine, more=["total_steps=300", *keep])
    assert first.returncode == 0, first.stderr[-2000:]
    d = harness.folder(tmp_path)
    more = ["total_steps=400", *keep]
    killed = harness.launch(TINY, tmp_path, fault="write:2", engine=engine, more=more)
    assert killed.returncode != 0
    status, _ = _state(d)
    assert status["total_steps"] == 400 and status.get("phase") != "finals", status
    again = harness.launch(TINY, tmp_path, engine=engine, more=more)
    assert again.returncode == 0, again.stderr[-2000:]
    status, config = _state(d)
    assert status["state"] == "done" and status["steps"] == 400 and "total_steps: 400" in config
    assert json.loads((d / "final/smooth/meta.json").read_text())["checkpoint_step"] == 400
    assert max(int(r["step"]) for r in harness.rows(d / "evaluations.csv")) == 400
    assert json.loads((d / "final@300/smooth/meta.json").read_text())["checkpoint_step"] == 300
