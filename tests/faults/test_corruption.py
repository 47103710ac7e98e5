"""Acceptance 3: a damaged latest checkpoint or a half CSV row never stops a run: it
resumes from the previous complete checkpoint (or the cut-back file), warns naming the
file, and ends with exactly the uninterrupted run's rows and model."""

import shutil

import pytest

from tests.faults import harness


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    """The short run SIGKILLed just after its second checkpoint's marker."""
    runs = tmp_path_factory.mktemp("killed")
    r = harness.launch(harness.SHORT, runs, "commit:2")
    assert r.returncode == harness.EXPECTED_RC["KILL"], r.stderr[-2000:]
    d = harness.folder(runs)
    steps = sorted(int(p.stem.split("_")[1]) for p in d.glob("checkpoints/checkpoint_*.json"))
    assert len(steps) == 2
    return runs, steps


def _copy(killed, tmp_path):
    runs, steps = killed
    shutil.copytree(runs, tmp_path / "runs")
    return tmp_path / "runs", harness.folder(tmp_path / "runs"), steps


def _truncate_buffer(d, last):
    p = d / f"checkpoints/buffer_{last}.npz"
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])
    return p, "damaged"


def _garbage_marker(d, last):
    p = d / f"checkpoints/checkpoint_{last}.json"
    p.write_bytes(b"\x00{not json")
    return p, "unreadable"


def _missing_model(d, last):
    p = d / f"checkpoints/resume_{last}.zip"
    p.unlink()
    return p, "missing"


def _half_row(d, last):
    p = d / "evaluations.csv"
    with open(p, "a") as f:
        f.write("300,smooth,1000003,12.5")
    return p, "half row"


def _cut_committed_rows(d, last):
    p = d / "train_episodes.csv"
    data = p.read_bytes()
    p.write_bytes(data[: len(data) - 7])  # the last committed row loses its end
    return p, "lost rows written before checkpoint"


def _check(killed, tmp_path, short_ref, damage):
    runs, d, steps = _copy(killed, tmp_path)
    path, what = damage(d, steps[-1])
    r = harness.launch(harness.SHORT, runs)
    assert r.returncode == 0, r.stderr[-3000:]
    log = r.stdout + r.stderr
    warned = [line for line in log.splitlines() if "WARNING" in line and str(path) in line]
    assert warned and what in warned[0], log[-3000:]
    harness.assert_same(harness.ledger(d), short_ref)
    return log


def test_truncated_buffer_falls_back_to_the_previous_checkpoint(killed, tmp_path, short_ref):
    log = _check(killed, tmp_path, short_ref, _truncate_buffer)
    assert f"from step {killed[1][0]}" in log


def test_half_csv_row_is_cut_back(killed, tmp_path, short_ref):
    log = _check(killed, tmp_path, short_ref, _half_row)
    assert f"from step {killed[1][1]}" in log


@pytest.mark.slow
@pytest.mark.parametrize("damage", [_garbage_marker, _missing_model, _cut_committed_rows])
def test_damaged_checkpoint_falls_back(killed, tmp_path, short_ref, damage):
    log = _check(killed, tmp_path, short_ref, damage)
    assert f"from step {killed[1][0]}" in log
