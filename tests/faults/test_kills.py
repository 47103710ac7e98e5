"""Acceptance 2: a run killed anywhere and relaunched ends with exactly the rows (wall
times aside) and the model of the uninterrupted run.

Write indices of the Wagner harness run (``harness.WAGNER`` and ``harness.SHORT`` write
in the same order): 1 config.yaml, 2 command.txt, 3 status.json; then per evaluation
(k = 0, 1, 2, base = 3 + 9k): base+1 model_<N>.zip, +2 evaluations.csv,
+3 train_episodes.csv, +4 resume_<c>.zip, +5 buffer_<c>.npz, +6 state_<c>.pkl,
+7 checkpoint_<c>.json (the marker), +8 latest.json, +9 status.json; at the end 31
model_<total>.zip, 32 evaluations.csv, 33 train_episodes.csv, 34 model.zip, 35 status.json.
"""

import random

import pytest

from tests.faults import harness

FIRST_CHECKPOINT = [f"write:{i}" for i in range(4, 13)]  # every file of one checkpoint
FINAL = [f"write:{i}" for i in range(31, 36)]
AFTER_MARKER = ["commit:1", "commit:2"]
IN_EVALUATION = ["eval:1", "eval:3"]
RANDOM_STEPS = [f"step:{s}" for s in sorted(random.Random(9).sample(range(1, 800), 4))]
KILLS = FIRST_CHECKPOINT + FINAL + AFTER_MARKER + IN_EVALUATION + RANDOM_STEPS
TERMS = ["write:8:TERM", "eval:2:TERM", "commit:1:TERM", "write:34:TERM", "step:517:TERM"]


@pytest.mark.parametrize("fault", ["write:8", "eval:3:TERM"])
# the buffer half-written; SIGTERM during an evaluation (the slow tier has the rest)
def test_fast_kills_resume_exactly(tmp_path, short_ref, fault):
    d, _ = harness.kill_case(harness.SHORT, tmp_path, fault)
    harness.assert_same(harness.ledger(d), short_ref)


@pytest.mark.slow
@pytest.mark.parametrize("fault", KILLS + TERMS)
def test_wagner_smoke_killed_anywhere_resumes_exactly(tmp_path, wagner_ref, fault):
    assert len(KILLS) + 1 >= 20 and len(TERMS) >= 5  # + the external kill below
    d, _ = harness.kill_case(harness.WAGNER, tmp_path, fault)
    harness.assert_same(harness.ledger(d), wagner_ref)


@pytest.mark.slow
def test_wagner_smoke_killed_from_outside_at_a_random_time(tmp_path, wagner_ref):
    d = harness.external_kill(harness.WAGNER, tmp_path, random.Random(4).uniform(0.5, 6.0))
    harness.assert_same(harness.ledger(d), wagner_ref)


@pytest.mark.slow
def test_viscous_smoke_killed_in_its_buffer_write_resumes_exactly(tmp_path, viscous_ref):
    d, _ = harness.kill_case(harness.VISCOUS, tmp_path, "write:8")
    harness.assert_same(harness.ledger(d), viscous_ref)
