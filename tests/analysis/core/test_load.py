"""Loader: run folders → tidy frames with the documented columns (docs/run-folder.md)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.core import load
from sweep.ledger import rundir
from tests.analysis import fixture_runs as fx

DOC = Path(__file__).resolve().parents[3] / "docs" / "run-folder.md"

DOCUMENTED_CELL_KEYS = [
    "name",
    "env",
    "disturbance",
    "obs",
    "memory",
    "agent",
    "gain",
    "fidelity",
    "scale",
    "seed",
    "total_steps",
    "eval_disturbances",
]
DOCUMENTED_EVALUATION_COLUMNS = [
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


def _doc_table(section: str) -> list[str]:
    text = DOC.read_text()
    body = text.split(section, 1)[1].split("\n###", 1)[0]
    return re.findall(r"^\| `([a-z_0-9]+)` \|", body, flags=re.M)


def test_columns_match_the_run_folder_doc():
    """The reader (``analysis``) and the writer (``sweep``'s run session) each keep the
    file format's columns (``analysis`` never imports ``sweep``): both equal the doc's."""
    assert _doc_table("### `evaluations.csv` columns") == DOCUMENTED_EVALUATION_COLUMNS
    cell_text = DOC.read_text().split("### `cell` keys", 1)[1].split("###", 1)[0]
    found = re.findall(r"`([a-z_0-9]+)`", cell_text)
    assert [k for k in found if k in DOCUMENTED_CELL_KEYS] == DOCUMENTED_CELL_KEYS
    assert list(load.CELL_KEYS) == DOCUMENTED_CELL_KEYS
    assert list(load.EVALUATION_COLUMNS) == DOCUMENTED_EVALUATION_COLUMNS
    assert list(rundir.EVAL_COLUMNS) == DOCUMENTED_EVALUATION_COLUMNS
    assert list(load.EPISODE_COLUMNS) == list(rundir.EPISODE_COLUMNS)


def test_evaluations_frame(run_data):
    ev = run_data.evaluations
    assert list(ev.columns) == [
        *DOCUMENTED_CELL_KEYS,
        "cell",
        "run",
        *DOCUMENTED_EVALUATION_COLUMNS,
    ]
    # one row per evaluation episode
    curves = ev[ev["name"] == "wagner_curves"]
    assert len(curves) == 2 * 3 * 2 * 10 * fx.N_CHECKPOINTS * fx.EVAL_EPISODES
    assert ev["memory"].dtype.kind == "i" and ev["seed"].dtype.kind == "i"
    assert ev["terminated"].dtype == bool
    assert ev.loc[ev["env"] == "wagner", "power_mean"].isna().all()
    row = curves[
        (curves["obs"] == "pressure")
        & (curves["memory"] == 2)
        & (curves["seed"] == 3)
        & (curves["step"] == 50_000)
        & (curves["episode_seed"] == 1_000_004)
        & (curves["disturbance"] == "smooth")
    ]
    assert len(row) == 1
    assert row["return"].iloc[0] == pytest.approx(fx.curve_return("pressure", 2, 3, 50_000, 4))
    assert row["cell"].iloc[0] == "wagner__smooth__pressure__m2__td3"
    assert row["eval_disturbances"].iloc[0] == "smooth"


def test_episodes_and_series_frames(run_data):
    ep, se = run_data.episodes, run_data.series
    assert list(ep.columns) == [*DOCUMENTED_CELL_KEYS, "cell", "run", "label", "final"] + [
        c for c in DOCUMENTED_EVALUATION_COLUMNS if c not in ("step", "wall_time")
    ]
    base = ep[(ep["name"] == "wagner_baselines") & (ep["agent"] == "lqg")]
    assert sorted(base["label"].unique()) == ["impulsive", "smooth"]
    assert (base["label"] == "smooth").sum() == 1000
    assert {"label", "episode_seed", "k", "t", "h_ddot", "c_L", "c_D", "power"} <= set(se)
    vis = se[(se["env"] == "viscous") & (se["agent"] == "none") & (se["label"] == "extreme")]
    assert len(vis) == 100 and vis["c_D"].notna().all()
    assert ep.loc[ep["agent"] == "proportional-0.5", "gain"].eq(0.5).all()


def test_config_cell_wins_and_path_is_the_fallback(tmp_path):
    d = fx.write_run(
        tmp_path,
        "x",
        "wagner",
        "smooth",
        "pressure",
        2,
        "td3",
        7,
        fx.evaluations("pressure", 2, 7, ("smooth",)),
    )
    (d.parent.parent.parent / "y").mkdir()
    cell = load.read_cell(d)
    assert cell["fidelity"] == "paper" and cell["total_steps"] == 120_000
    (d / "config.yaml").unlink()
    cell = load.read_cell(d)
    assert (cell["name"], cell["env"], cell["disturbance"], cell["obs"]) == (
        "x",
        "wagner",
        "smooth",
        "pressure",
    )
    assert (cell["memory"], cell["agent"], cell["seed"], cell["fidelity"]) == (2, "td3", 7, None)


def test_partial_and_broken_files_are_skipped(tmp_path):
    d = fx.write_run(
        tmp_path,
        "x",
        "wagner",
        "smooth",
        "no_wake",
        1,
        "td3",
        0,
        fx.evaluations("no_wake", 1, 0, ("smooth",)),
    )
    empty = fx.write_run(tmp_path, "x", "wagner", "smooth", "no_wake", 1, "td3", 1)
    (empty / "evaluations.csv").write_text("")
    (empty / "final" / "smooth").mkdir(parents=True)
    (empty / "final" / "smooth" / "episodes.csv").write_text("return\n")
    with pytest.warns(UserWarning):
        ev = load.load_evaluations(tmp_path)
    assert set(ev["seed"]) == {0}
    assert len(load.load_episodes(tmp_path)) == 0
    assert list(load.load_episodes(tmp_path).columns)[-1] == "terminated"
    assert load.load_vorticity(d, "smooth") is None
    assert load.load_all(tmp_path / "nowhere").evaluations.empty


def test_vorticity(run_tree):
    run = fx.run_dir(
        run_tree, "viscous_baselines", "viscous", "two_pulses", "no_wake", 4, "none", 0
    )
    v = load.load_vorticity(run, "extreme")
    assert v["omega"].shape == (len(v["t"]), len(v["y"]), len(v["x"]))
    assert np.array_equal(v["alpha"], np.zeros(4))
    assert isinstance(load.load_status(run_tree), pd.DataFrame)
