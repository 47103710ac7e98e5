"""The uninterrupted reference runs, once per session."""

import pytest

from tests.faults import harness


def _reference(tmp_path_factory, args, name):
    runs = tmp_path_factory.mktemp(name)
    r = harness.launch(args, runs)
    assert r.returncode == 0, r.stderr[-3000:]
    return harness.ledger(harness.folder(runs))


@pytest.fixture(scope="session")
def short_ref(tmp_path_factory):
    return _reference(tmp_path_factory, harness.SHORT, "short_ref")


@pytest.fixture(scope="session")
def wagner_ref(tmp_path_factory):
    return _reference(tmp_path_factory, harness.WAGNER, "wagner_ref")


@pytest.fixture(scope="session")
def short_perturbed_ref(tmp_path_factory):
    return _reference(tmp_path_factory, harness.PERTURBED, "short_perturbed_ref")


@pytest.fixture(scope="session")
def short_sac_ref(tmp_path_factory):
    return _reference(tmp_path_factory, harness.with_agent(harness.SHORT, "sac"), "short_sac_ref")


@pytest.fixture(scope="session")
def wagner_sac_ref(tmp_path_factory):
    args = harness.with_agent(harness.WAGNER, "sac")
    return _reference(tmp_path_factory, args, "wagner_sac_ref")


@pytest.fixture(scope="session")
def viscous_ref(tmp_path_factory):
    return _reference(tmp_path_factory, harness.VISCOUS, "viscous_ref")


@pytest.fixture(scope="session")
def population_ref(tmp_path_factory):
    """The uninterrupted P = 3 population (one ledger per member, by folder name)."""
    runs = tmp_path_factory.mktemp("population_ref")
    r = harness.launch(harness.POPULATION, runs, engine="population")
    assert r.returncode == 0, r.stderr[-3000:]
    return {d.name: harness.ledger(d) for d in harness.folders(runs)}


@pytest.fixture(scope="session")
def short_population_ref(tmp_path_factory):
    runs = tmp_path_factory.mktemp("short_population_ref")
    r = harness.launch(harness.SHORT, runs, engine="population")
    assert r.returncode == 0, r.stderr[-3000:]
    return harness.ledger(harness.folder(runs))
