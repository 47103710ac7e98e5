"""Acceptance 3: a damaged latest checkpoint or a half CSV row never stops a run: it
resumes from the previous complete checkpoint (or the cut-back file), warns naming the
file, and ends with exactly the uninterrupted run's rows and model."""

import shutil

import pytest

from tests.faults import harness


def _killed(tmp_path_factory, agent):
    """The short run of ``agent`` SIGKILLed just after its second checkpoint's marker."""
    runs = tmp_path_factory.mktemp(f"killed_{agent}")
    r = harness.launch(harness.with_agent(harness.SHORT, agent), runs, "commit:2")
    assert r.returncode == harness.EXPECTED_RC["KILL"], r.stderr[-2000:]
    d = harness.folder(runs)
    steps = sorted(int(p.stem.split("_")[1]) for p in d.glob("checkpoints/checkpoint_*.json"))
    assert len(steps) == 2
    return runs, steps


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    return _killed(tmp_path_factory, "td3")


@pytest.fixture(scope="module")
def killed_sac(tmp_path_factory):
    return _killed(tmp_path_factory, "sac")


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


def _check(killed, tmp_path, short_ref, damage, agent="td3"):
    runs, d, steps = _copy(killed, tmp_path)
    path, what = damage(d, steps[-1])
    r = harness.launch(harness.with_agent(harness.SHORT, agent), runs)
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


# SAC: the same fallbacks, in the slow tier (its fast kill test already resumes a SAC run
# from a checkpoint; the fallback itself is the session's, whatever the agent).
SAC_DAMAGES = [_truncate_buffer, _half_row, _garbage_marker, _missing_model, _cut_committed_rows]


@pytest.mark.slow
@pytest.mark.parametrize("damage", SAC_DAMAGES)
def test_sac_damaged_checkpoint_falls_back(killed_sac, tmp_path, short_sac_ref, damage):
    log = _check(killed_sac, tmp_path, short_sac_ref, damage, agent="sac")
    first, last = killed_sac[1]
    assert f"from step {last if damage is _half_row else first}" in log
