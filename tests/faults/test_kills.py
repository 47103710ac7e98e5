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


SLOW = pytest.mark.slow
#: SIGTERM during an evaluation, per agent, in the fast tier; the buffer half-written and
#: the rest in the slow tier (SAC's entropy state and policy sampling are resumed too).
FAST_KILLS = [
    *[(agent, "eval:3:TERM") for agent in harness.AGENTS],
    *[pytest.param(agent, "write:8", marks=SLOW) for agent in harness.AGENTS],
]


@pytest.mark.parametrize("agent, fault", FAST_KILLS)
def test_fast_kills_resume_exactly(tmp_path, request, agent, fault):
    ref = harness.reference(request, "short", agent)
    d, _ = harness.kill_case(harness.with_agent(harness.SHORT, agent), tmp_path, fault)
    got = harness.ledger(d)
    harness.assert_same(got, ref)
    if agent == "sac":
        harness.assert_sac_state(got)


#: SIGTERM inside ``model.save``: the 6th write into the first checkpoint's save buffer is
#: inside ``torch.save``, whose zip writer turns the signal's exception into a RuntimeError
@pytest.mark.parametrize("engine", harness.ENGINES)
def test_sigterm_inside_a_model_save_is_a_stop(tmp_path, request, engine):
    ref = request.getfixturevalue("short_ref" if engine == "sb3" else "short_population_ref")
    d, _ = harness.kill_case(harness.SHORT, tmp_path, "save:6:TERM", engine=engine)
    harness.assert_same(harness.ledger(d), ref)


#: a perturbed run killed mid-episode (step 350: resumed from the step-300 checkpoint, so the
#: noise generator and the lag state must come back as they were), the rest in the slow tier
PERTURBED_KILLS = ["step:350", *[pytest.param(f, marks=SLOW) for f in ("write:8", "eval:3:TERM")]]


@pytest.mark.parametrize("fault", PERTURBED_KILLS)
def test_perturbed_run_killed_resumes_exactly(tmp_path, short_perturbed_ref, short_ref, fault):
    d, _ = harness.kill_case(harness.PERTURBED, tmp_path, fault)
    harness.assert_same(harness.ledger(d), short_perturbed_ref)
    # the perturbation acted: the same seed trained clean learns other numbers
    assert short_perturbed_ref["evaluations"] != short_ref["evaluations"]


@SLOW
@pytest.mark.parametrize("agent", harness.AGENTS)
@pytest.mark.parametrize("fault", KILLS + TERMS)
def test_wagner_smoke_killed_anywhere_resumes_exactly(tmp_path, request, agent, fault):
    assert len(KILLS) + 1 >= 20 and len(TERMS) >= 5  # + the external kill below
    ref = harness.reference(request, "wagner", agent)
    d, _ = harness.kill_case(harness.with_agent(harness.WAGNER, agent), tmp_path, fault)
    harness.assert_same(harness.ledger(d), ref)


@SLOW
@pytest.mark.parametrize("agent", harness.AGENTS)
def test_wagner_smoke_killed_from_outside_at_a_random_time(tmp_path, request, agent):
    ref = harness.reference(request, "wagner", agent)
    args = harness.with_agent(harness.WAGNER, agent)
    d = harness.external_kill(args, tmp_path, random.Random(4).uniform(0.5, 6.0))
    harness.assert_same(harness.ledger(d), ref)


@pytest.mark.slow
def test_viscous_smoke_killed_in_its_buffer_write_resumes_exactly(tmp_path, viscous_ref):
    d, _ = harness.kill_case(harness.VISCOUS, tmp_path, "write:8")
    harness.assert_same(harness.ledger(d), viscous_ref)


# The population harness (P = 3, harness.POPULATION) writes 105 files in all: 9 at the
# start (config.yaml, command.txt, status.json per member), then per member and checkpoint
# model_<N>.zip and evaluations.csv at the evaluation, and at its next rollout start
# train_episodes.csv, resume_<c>.zip, buffer_<c>.npz, state_<c>.pkl, the marker,
# latest.json and status.json; 12 evaluations, 9 commits.
POPULATION_KILLS = [
    "write:5",  # a member's command.txt, before any training
    *[f"write:{i}" for i in (12, 13, 14, 15, 16, 17)],  # the first checkpoint's files
    "write:45",
    "write:80",
    "write:103",  # the last member's model.zip or status
    "commit:2",
    "commit:7",
    "eval:2",
    "eval:10",
]
POPULATION_TERMS = ["write:15:TERM", "eval:5:TERM", "commit:4:TERM"]


def _assert_members_same(dirs, ref):
    assert sorted(d.name for d in dirs) == sorted(ref)
    for d in dirs:
        harness.assert_same(harness.ledger(d), ref[d.name])


@pytest.mark.parametrize(
    "fault", ["eval:3:TERM", pytest.param("write:8", marks=pytest.mark.slow)]
)  # SIGTERM during an evaluation (the slow tier has the buffer write and the rest)
def test_fast_population_kills_resume_exactly(tmp_path, short_population_ref, fault):
    d, _ = harness.kill_case(harness.SHORT, tmp_path, fault, engine="population")
    harness.assert_same(harness.ledger(d), short_population_ref)


@pytest.mark.slow
@pytest.mark.parametrize("fault", POPULATION_KILLS + POPULATION_TERMS)
def test_population_killed_anywhere_resumes_every_member_exactly(tmp_path, population_ref, fault):
    assert len(POPULATION_KILLS) >= 10 and len(POPULATION_TERMS) >= 3
    dirs, _ = harness.kill_members(harness.POPULATION, tmp_path, fault, engine="population")
    _assert_members_same(dirs, population_ref)


@pytest.mark.slow  # it needs the P = 3 reference of the slow kill harness
def test_population_checkpoint_sits_where_the_member_has_nothing_in_flight(population_ref):
    """The harness's references themselves: every member stopped at 800 steps with four
    evaluations, and its training rows are whole episodes (no step repeated)."""
    for led in population_ref.values():
        assert sorted({int(r["step"]) for r in led["evaluations"]}) == [200, 400, 600, 800]
        steps = [int(r["step"]) for r in led["train"]]
        assert steps == sorted(set(steps))
