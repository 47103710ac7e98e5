"""The claims table (README status box): verdicts from the runs, and no drift."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from analysis.paper.claims import BEGIN, END, claims_table, render, replace_box
from tests.analysis.fixture_runs import build_budgets, episodes, write_run

ROOT = Path(__file__).resolve().parents[3]


def _set(run: Path, **cell) -> None:
    doc = yaml.safe_load((run / "config.yaml").read_text())
    doc["cell"].update(cell)
    (run / "config.yaml").write_text(yaml.safe_dump(doc))


def _viscous_rl(root: Path, obs: str, returns: dict[str, list[float]], total: int) -> None:
    n = len(next(iter(returns.values())))
    for seed in range(n):
        finals = {
            label: (episodes([values[seed]], env="viscous"), None, None)
            for label, values in returns.items()
        }
        run = write_run(root, "h", "viscous", "two_pulses", obs, 4, "td3", seed, finals=finals)
        _set(run, total_steps=total)


def _p(root: Path, gain: float, rep: float, ext: float) -> None:
    finals = {
        "representative": (episodes([rep], env="viscous"), None, None),
        "extreme": (episodes([ext], env="viscous"), None, None),
    }
    write_run(
        root, "t", "viscous", "two_pulses", "no_wake", 4, f"proportional-{gain}", 0, finals=finals
    )


def _rows(root: Path) -> dict[str, list]:
    out: dict[str, list] = {}
    for row in claims_table(root):
        out.setdefault(row.claim, []).append(row)
    return out


PRESSURE = "viscous, representative episode: RL with pressure higher than RL without"
REPRESENTATIVE = "viscous, representative episode: RL > best P-control"
EXTREME = "viscous, extreme episode: RL > P-control"


def test_viscous_claims_follow_the_rank_test(tmp_path):
    _viscous_rl(
        tmp_path, "pressure", {"representative": [81, 82, 84, 85, 86], "extreme": [-60, -50,
        -55, -52, -58]}, 100_000
    )  # fmt: skip
    _viscous_rl(
        tmp_path, "no_wake", {"representative": [78, 79, 80, 77, 76], "extreme": [-40, -30,
        -35, -90, -38]}, 100_000
    )  # fmt: skip
    _p(tmp_path, 0.25, 70.0, -90.0)
    _p(tmp_path, 0.5, 76.0, -82.0)
    rows = _rows(tmp_path)
    (pressure,) = rows[PRESSURE]
    # all five pressure seeds above all five without: the exact one-sided p is 1/252
    assert pressure.verdict == "holds (Mann–Whitney p = 0.004)"
    assert pressure.ours.startswith("83.6 ± 1.9 vs 78.0 ± 1.4; Δ +5.6 [")  # ddof = 0
    assert pressure.budget == "10^5 steps, 5 + 5 seeds"
    (rep,) = rows[REPRESENTATIVE]
    assert "vs best P 76.0 (K_p = 0.5)" in rep.ours
    # pressure: five of five above 76 (p = 1/32); no pressure: 76 ties, one of four below
    assert rep.verdict.startswith("holds for pressure (Wilcoxon p = 0.031); not shown for no ")
    (ext,) = rows[EXTREME]
    # no pressure's seed 3 (-90) below the best P (-82): the rank test does not show it
    assert "vs best P -82.0 (K_p = 0.5)" in ext.ours
    assert ext.verdict.startswith("holds for pressure (Wilcoxon p = 0.031); not shown for no")


def test_a_run_with_the_authors_settings_is_not_one_of_the_policies(tmp_path):
    """``fidelity=authors_code`` changes the sensors and the target noise: its seed is not a
    sixth pressure policy of the paper's agent."""
    _viscous_rl(tmp_path, "pressure", {"representative": [81, 82, 84, 85, 86]}, 100_000)
    _viscous_rl(tmp_path, "no_wake", {"representative": [78, 79, 80, 77, 76]}, 100_000)
    authors = write_run(
        tmp_path, "a", "viscous", "two_pulses", "pressure", 4, "td3", 0,
        finals={"representative": (episodes([40.0], env="viscous"), None, None)},
    )  # fmt: skip
    _set(authors, total_steps=100_000, fidelity="authors_code")
    (pressure,) = _rows(tmp_path)[PRESSURE]
    assert pressure.budget == "10^5 steps, 5 + 5 seeds", pressure
    assert pressure.ours.startswith("83.6 ± 1.9 vs 78.0 ± 1.4"), pressure


def test_verdicts_turn_when_the_order_does(tmp_path):
    _viscous_rl(tmp_path, "pressure", {"representative": [70, 71, 72, 73, 69]}, 20_000)
    _viscous_rl(tmp_path, "no_wake", {"representative": [78, 79, 80, 81, 82]}, 20_000)
    _p(tmp_path, 0.5, 76.0, -82.0)
    rows = _rows(tmp_path)
    (pressure,) = rows[PRESSURE]
    assert pressure.verdict == "does not hold (the other way: Mann–Whitney p = 0.004)"
    assert pressure.budget.startswith("2·10^4 steps")
    (rep,) = rows[REPRESENTATIVE]
    assert rep.verdict == (
        "does not hold for pressure (the other way: Wilcoxon p = 0.031); "
        "holds for no pressure (Wilcoxon p = 0.031)"
    )


def test_three_seeds_cannot_show_an_order_and_say_so(tmp_path):
    """3 + 3 seeds, every pressure seed above: the exact one-sided p is 1/20 = 0.05, never
    below the 5 % level: "not shown" with the small-n note, never "holds"."""
    _viscous_rl(tmp_path, "pressure", {"representative": [84.0, 85.0, 86.0]}, 20_000)
    _viscous_rl(tmp_path, "no_wake", {"representative": [78.0, 79.0, 80.0]}, 20_000)
    _p(tmp_path, 0.5, 76.0, -82.0)
    rows = _rows(tmp_path)
    (pressure,) = rows[PRESSURE]
    assert pressure.verdict == ("not shown (3 + 3 seeds: the rank test cannot go below p = 0.05)")
    (rep,) = rows[REPRESENTATIVE]
    assert rep.verdict == (
        "not shown for pressure (3 seeds: the rank test cannot go below p = 0.12); "
        "not shown for no pressure (3 seeds: the rank test cannot go below p = 0.12)"
    )


def test_one_seed_verdicts_have_no_rank_test(tmp_path):
    _viscous_rl(tmp_path, "pressure", {"representative": [71.0], "extreme": [-54.0]}, 20_000)
    _viscous_rl(
        tmp_path, "no_wake", {"representative": [78.0, 79.0], "extreme": [-34, -36]}, 20_000
    )
    _p(tmp_path, 0.5, 76.0, -82.0)
    rows = _rows(tmp_path)
    (pressure,) = rows[PRESSURE]
    assert pressure.verdict == "not shown (1 seed: no rank test)"
    assert pressure.budget == "2·10^4 steps, 1 + 2 seeds"
    (rep,) = rows[REPRESENTATIVE]
    assert rep.verdict.startswith("not shown for pressure (1 seed: no rank test)")


def test_one_agent_of_one_seed_reads_one_seed(tmp_path):
    _viscous_rl(tmp_path, "pressure", {"representative": [85.0], "extreme": [-38.0]}, 200_000)
    _p(tmp_path, 0.5, 76.0, -82.0)
    (rep,) = _rows(tmp_path)[REPRESENTATIVE]
    assert rep.budget == "2·10^5 steps, 1 seed"
    assert rep.verdict == "not shown for pressure (1 seed: no rank test)"


def test_unfinished_runs_are_counted_not_used(tmp_path):
    _viscous_rl(tmp_path, "pressure", {"representative": [90.0]}, 100_000)
    run = tmp_path / "h" / "viscous__two_pulses__pressure__m4__td3" / "seed_0"
    (run / "status.json").write_text(
        json.dumps({"state": "running", "steps": 23_000, "total_steps": 100_000})
    )
    rows = _rows(tmp_path)
    (pressure,) = rows[PRESSURE]
    assert pressure.verdict == (
        "not measured: not finished: pressure seed 0 at 23000/100000 steps "
        "(last recorded state: running)"
    )
    assert pressure.ours == "—" and pressure.budget == "10^5 steps"


def test_a_verdict_at_every_budget_reached(tmp_path):
    """The budgets fixture: 2·10^4 (gallery, 3 + 3 seeds), 10^5 (5 + 5, three of each
    from the kept final@100000 of runs since extended, one of them still training), 2·10^5
    (2 + 2 done, one of each not finished); an earlier attempt's unfinished run is named at
    10^5, never drawn. Budgets come from each run's config and status, not its name."""
    build_budgets(tmp_path)
    rows = _rows(tmp_path)
    pressure = rows[PRESSURE]
    assert [r.budget.split(",")[0] for r in pressure] == [
        "2·10^4 steps",
        "10^5 steps",
        "2·10^5 steps",
    ]
    low, mid, high = pressure
    assert low.budget == "2·10^4 steps, 3 + 3 seeds"
    assert low.verdict == "not shown (3 + 3 seeds: the rank test cannot go below p = 0.05)"
    assert low.ours.startswith("72.0 ± 0.8 vs 78.5 ± 0.4")
    assert mid.budget == (
        "10^5 steps, 5 + 5 seeds; not finished: pressure seed 0 at 15089/100000 steps "
        "(last recorded state: running)"
    )
    assert mid.verdict == "holds (Mann–Whitney p = 0.004)"
    assert mid.ours.startswith("84.0 ± 1.4 vs 78.0 ± 1.4")  # the kept 10^5 tables
    assert high.budget == (
        "2·10^5 steps, 2 + 2 seeds; not finished: no_wake seed 2 at 150000/200000 steps "
        "(last recorded state: running), pressure seed 2 at 150000/200000 steps (last "
        "recorded state: running)"
    )
    assert high.verdict == "not shown (2 + 2 seeds: the rank test cannot go below p = 0.17)"
    assert high.ours.startswith("86.5 ± 0.5 vs 80.5 ± 0.5")
    rep = rows[REPRESENTATIVE]
    assert "vs best P 76.5 (K_p = 0.5)" in rep[1].ours
    assert rep[1].verdict.startswith("holds for pressure (Wilcoxon p = 0.031); not shown for")
    ext = rows[EXTREME]
    assert [r.verdict for r in ext][1] == (
        "holds for both (pressure Wilcoxon p = 0.031, no pressure Wilcoxon p = 0.031)"
    )
    assert "best P -78.0 (K_p = 0.25)" in ext[1].ours


@pytest.mark.parametrize("shift", [0.0, 10.0])
def test_wagner_and_population_claims(tmp_path, shift):
    rng = np.random.default_rng(0)
    draws = [176.0 + rng.normal(0.0, 2.0, 30) for _ in range(5)]
    for name, engine in (("s", "sb3"), ("p", "population")):
        for seed in range(5):
            values = draws[seed] + (shift if engine == "population" else 0.0)
            # on impulsive episodes the population is lower by as much: each label is its own row
            impulsive = draws[seed] + 5.0 - (shift if engine == "population" else 0.0)
            run = write_run(
                tmp_path,
                name,
                "wagner",
                "smooth",
                "full_wake",
                2,
                "td3",
                seed,
                finals={
                    "smooth": (episodes(values), None, None),
                    "impulsive": (episodes(impulsive), None, None),
                },
            )
            doc = yaml.safe_load((run / "config.yaml").read_text())
            doc["engine"] = {"name": engine}
            (run / "config.yaml").write_text(yaml.safe_dump(doc))
            _set(run, total_steps=50_000)
    write_run(
        tmp_path,
        "b",
        "wagner",
        "mixed",
        "no_wake",
        1,
        "lqg",
        0,
        # LQG on RL's 30 episodes 173, on 50 more 300: only the shared ones may count
        finals={"smooth": (episodes(np.r_[np.full(30, 173.0), np.full(50, 300.0)]), None, None)},
    )
    rows = {r.claim: r for r in claims_table(tmp_path)}
    wagner = rows["Wagner, smooth episodes: RL trained on smooth above LQG (the policies' medians)"]
    assert wagner.verdict == "holds (Wilcoxon p = 0.031)"  # the SB3 seeds only: 5 of 5 above
    assert wagner.budget == "5·10^4 steps, 5 seeds × 30 episodes"
    assert "vs 173.0 on the same 30 episodes (5 of 5 seeds above)" in wagner.ours
    pop = rows["population engine (fp32) = SB3 engine, smooth-trained Wagner cell, smooth episodes"]
    if shift == 0.0:
        assert pop.verdict == "holds (no difference detected)"
    else:
        assert pop.verdict.startswith("does not hold (population higher: Mann–Whitney p = ")
        assert "Δ mean of seed medians +10.00" in pop.ours
    assert "5 + 5 seeds" in pop.budget
    imp = rows[
        "population engine (fp32) = SB3 engine, smooth-trained Wagner cell, impulsive episodes"
    ]
    if shift == 0.0:
        assert imp.verdict == "holds (no difference detected)"
    else:
        assert imp.verdict.startswith("does not hold (SB3 higher: Mann–Whitney p = ")
        assert "Δ mean of seed medians -10.00" in imp.ours


def test_readme_box_is_what_the_published_runs_give():
    """The status box may only change with the runs: rewrite it with ``python -m analysis
    claims --runs results/runs --write README.md``."""
    readme = (ROOT / "README.md").read_text()
    assert BEGIN in readme and END in readme
    box = render(claims_table(ROOT / "results" / "runs"), "results/runs")
    assert replace_box(readme, box) == readme


def test_two_sweeps_of_one_seed_are_two_policies(tmp_path):
    """A gallery and a study of the same Wagner cell, seeds 0–2 each: six policies, each
    with its own median, never one median per seed over two policies' episodes."""
    levels = {"gallery": [180.0, 181.0, 182.0], "study": [170.0, 171.0, 172.0]}
    for name, per_seed in levels.items():
        for seed, level in enumerate(per_seed):
            finals = {"smooth": (episodes(np.full(30, level)), None, None)}
            run = write_run(tmp_path, name, "wagner", "smooth", "full_wake", 2, "td3", seed,
                            finals=finals)  # fmt: skip
            _set(run, total_steps=50_000)
    write_run(tmp_path, "b", "wagner", "mixed", "no_wake", 1, "lqg", 0,
              finals={"smooth": (episodes(np.full(30, 175.0)), None, None)})  # fmt: skip
    row = {r.claim: r for r in claims_table(tmp_path)}[
        "Wagner, smooth episodes: RL trained on smooth above LQG (the policies' medians)"
    ]
    assert row.budget == "5·10^4 steps, 6 policies of 3 seeds × 30 episodes"
    # pooled per seed over both sweeps the medians would be 175, 176, 177: "2 of 3 seeds"
    assert "(3 of 6 policies above)" in row.ours


@pytest.mark.parametrize(
    ("levels", "verdict"),
    [
        # all five below: the exact one-sided p is 1/2^5 = 0.031
        ([180.0, 181.0, 182.0, 183.0, 184.0], "does not hold (below LQG: Wilcoxon p = 0.031)"),
        ([184.0, 186.0, 187.0, 191.0, 192.0], "holds (not detectably below LQG: Wilcoxon p = "),
        ([190.0, 191.0, 192.0, 193.0, 194.0], "holds"),
    ],
)
def test_the_impulsive_claim_is_a_rank_test_against_lqg(tmp_path, levels, verdict):
    """Trained on impulsive, RL "matches" LQG unless its policies' medians are below LQG's
    (189) by a one-sided Wilcoxon test; the smooth-trained cell does not enter."""
    for seed, level in enumerate(levels):
        finals = {"impulsive": (episodes(np.full(20, level)), None, None)}
        run = write_run(tmp_path, "g", "wagner", "impulsive", "full_wake", 2, "td3", seed,
                        finals=finals)  # fmt: skip
        _set(run, total_steps=50_000)
        finals = {"impulsive": (episodes(np.full(20, 100.0)), None, None)}
        run = write_run(tmp_path, "g", "wagner", "smooth", "full_wake", 2, "td3", seed,
                        finals=finals)  # fmt: skip
        _set(run, total_steps=50_000)
    write_run(tmp_path, "b", "wagner", "mixed", "no_wake", 1, "lqg", 0,
              finals={"impulsive": (episodes(np.full(20, 189.0)), None, None)})  # fmt: skip
    row = {r.claim: r for r in claims_table(tmp_path)}[
        "Wagner, impulsive episodes: RL trained on impulsive matches LQG (median; "
        "one-sided rank test of the policies' medians)"
    ]
    if verdict.endswith("p = "):  # two below, three above: far from 5 %
        assert row.verdict.startswith(verdict) and float(row.verdict[len(verdict) : -1]) > 0.2
    else:
        assert row.verdict == verdict
    assert row.budget == "5·10^4 steps, 5 seeds × 20 episodes"
    above = sum(level > 189.0 for level in levels)
    assert f"vs 189.0 on the same 20 episodes ({above} of 5 seeds above)" in row.ours


def _cells(root: Path, levels: dict[tuple[str, str], list[float]], worst: float = -50.0) -> None:
    """Wagner boxplot cells of constant returns (trained on, evaluated on) → per-seed levels,
    with the no-control run whose worst episode on the same episodes is ``worst``."""
    by_cell: dict[str, dict[str, list[float]]] = {}
    for (trained, label), per_seed in levels.items():
        by_cell.setdefault(trained, {})[label] = per_seed
    for trained, labels in by_cell.items():
        for seed in range(len(next(iter(labels.values())))):
            finals = {
                lab: (episodes(np.full(10, v[seed])), None, None) for lab, v in labels.items()
            }
            run = write_run(root, "g", "wagner", trained, "full_wake", 2, "td3", seed,
                            finals=finals)  # fmt: skip
            _set(run, total_steps=50_000)
    nc = {
        lab: (episodes(np.r_[np.full(9, 20.0), worst]), None, None)
        for lab in ("smooth", "impulsive")
    }
    write_run(root, "b", "wagner", "mixed", "no_wake", 1, "none", 0, finals=nc)


TRANSFER = "Wagner: a policy does not automatically transfer to the other disturbance type"
MIXED = (
    "Wagner: mixed-trained policies slightly lower on each type than those trained on it, "
    "worst episode better than the cross-type ones"
)


def test_transfer_holds_when_a_cross_type_cell_is_lower_or_unstable(tmp_path):
    own = {("smooth", "smooth"): [178.0] * 3, ("impulsive", "impulsive"): [180.0] * 3}
    # both cross-type cells as good as the trained ones and stable: the claim fails
    _cells(tmp_path / "a", {**own, ("smooth", "impulsive"): [181.0] * 3,
                            ("impulsive", "smooth"): [179.0] * 3})  # fmt: skip
    row = {r.claim: r for r in claims_table(tmp_path / "a")}[TRANSFER]
    assert row.verdict == "does not hold (each transfers as well as trained)"
    assert row.budget == "5·10^4 steps, 3 + 3 seeds (trained on smooth + impulsive) × 10 episodes"
    # one smooth-trained policy worse on impulsive than no control's worst: unstable
    _cells(tmp_path / "b", {**own, ("smooth", "impulsive"): [181.0, 181.0, -60.0],
                            ("impulsive", "smooth"): [179.0] * 3})  # fmt: skip
    row = {r.claim: r for r in claims_table(tmp_path / "b")}[TRANSFER]
    assert row.verdict == "holds" and "1 of 3 unstable" in row.ours
    # impulsive-trained lower on smooth than the smooth-trained
    _cells(tmp_path / "c", {**own, ("smooth", "impulsive"): [181.0] * 3,
                            ("impulsive", "smooth"): [160.0] * 3})  # fmt: skip
    row = {r.claim: r for r in claims_table(tmp_path / "c")}[TRANSFER]
    assert row.verdict == "holds"
    assert (
        "impulsive-trained on smooth 160.0 vs 178.0 (smooth-trained), 0 of 3 unstable" in row.ours
    )


@pytest.mark.parametrize(
    ("mixed_impulsive", "verdict"),
    [(178.0, "holds"), (185.0, "does not hold (not lower on impulsive by the rank test)")],
)
def test_mixed_is_lower_on_each_type_with_a_better_worst_episode(
    tmp_path, mixed_impulsive, verdict
):
    levels = {
        ("smooth", "smooth"): [178.0] * 3, ("smooth", "impulsive"): [182.0, 182.0, -60.0],
        ("impulsive", "smooth"): [160.0] * 3, ("impulsive", "impulsive"): [180.0] * 3,
        ("mixed", "smooth"): [175.0] * 3, ("mixed", "impulsive"): [mixed_impulsive] * 3,
    }  # fmt: skip
    _cells(tmp_path, levels)
    row = {r.claim: r for r in claims_table(tmp_path)}[MIXED]
    assert row.verdict == verdict
    assert (
        f"impulsive: {mixed_impulsive:.1f} vs 180.0, worst {mixed_impulsive:.1f} vs -60.0"
        in row.ours
    )
    assert "smooth: 175.0 vs 178.0, worst 175.0 vs 160.0" in row.ours


def test_wagner_cell_claims_say_which_cell_is_missing(tmp_path):
    _cells(tmp_path, {("smooth", "smooth"): [178.0] * 2, ("smooth", "impulsive"): [180.0] * 2})
    rows = {r.claim: r for r in claims_table(tmp_path)}
    assert rows[TRANSFER].verdict == "not measured: no finished run trained on impulsive"
    assert rows[MIXED].verdict == (
        "not measured: no finished run trained on impulsive, trained on mixed"
    )


def test_too_few_policies_below_lqg_are_not_a_match(tmp_path):
    """Three policies all below LQG: the rank test cannot reject (p = 1/8), which is no
    evidence of a match."""
    _cells(tmp_path, {("impulsive", "impulsive"): [170.0, 171.0, 172.0]})
    write_run(tmp_path, "b", "wagner", "mixed", "no_wake", 1, "lqg", 0,
              finals={"impulsive": (episodes(np.full(10, 189.0)), None, None)})  # fmt: skip
    row = {r.claim: r for r in claims_table(tmp_path)}[
        "Wagner, impulsive episodes: RL trained on impulsive matches LQG (median; "
        "one-sided rank test of the policies' medians)"
    ]
    assert row.verdict == (
        "not measured: below LQG with 3 policies, too few for the rank test to reject (it needs 5)"
    )


def test_the_claims_figures_and_table_follow_the_budgets(tmp_path):
    """``claims --figures``: the Table's RL rows per budget (the kept 10^5 tables of the
    extended runs counted at 10^5; the unfinished seed 2 not at 2·10^5), the curves at the
    longest budget both agents finished, the per-budget figure."""
    import pandas as pd

    from analysis.paper.claims import Runs
    from analysis.paper.claims_figures import longest_common_budget, make_all

    build_budgets(tmp_path / "runs")
    assert longest_common_budget(Runs.load(tmp_path / "runs")) == 200_000
    names = {f.name for f in make_all(tmp_path / "runs", tmp_path / "out")}
    assert {"claims_viscous_training_curves.png", "claims_viscous_budgets.png"} <= names
    table = pd.read_csv(tmp_path / "out" / "claims_viscous_table.csv")
    rl = table[(table["controller"] == "RL, pressure") & (table["episode"] == "representative")]
    assert list(rl["budget"]) == ["2·10⁴", "10⁵", "2·10⁵"]
    assert list(rl["seeds"]) == [3, 5, 2]
    assert list(rl["return"]) == ["72 ± 0.82", "84 ± 1.4", "86.5 ± 0.5"]
    p = table[(table["controller"] == "proportional-0.5") & (table["episode"] == "extreme")]
    assert list(p["return"]) == ["-80"]
