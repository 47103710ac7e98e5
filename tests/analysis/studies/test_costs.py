"""``python -m analysis costs``: per-run time, CPU-hours and sweep wall time from the runs'
own ``status.json``, grouped by host; unfinished runs apart; paper rows extrapolated."""

import json
import re
import statistics
from pathlib import Path

import pytest
import yaml

from analysis.__main__ import main
from analysis.paper.figures import FIGURES
from analysis.studies import costs
from tests.analysis.fixture_runs import write_run

ROOT = Path(__file__).resolve().parents[3]
EPYC = {"model": "AMD EPYC 7B12", "flags": ["avx2", "fma"], "isa": "AVX2", "cores": 2}
XEON = {
    "model": "Intel Xeon Platinum 8481C",
    "flags": ["avx2", "fma", "avx512f", "avx512_bf16", "amx_tile", "amx_bf16"],
    "isa": "AMX",
    "cores": 2,
}
BUDGET = {"quick": {"total_steps": 50_000}, "paper": {"total_steps": 1_000_000}}


def _run(root, experiment, seed, status, *, agent="td3", scale="quick", finals=(), name=None):
    """A run folder launched as ``experiment=<experiment>`` (under ``name`` if given)."""
    name = name or experiment
    d = write_run(root, name, "wagner", "smooth", "full_wake", 2, agent, seed)
    doc = yaml.safe_load((d / "config.yaml").read_text())
    doc["cell"].update(
        scale=scale, total_steps=BUDGET[scale]["total_steps"] if agent == "td3" else 0
    )
    doc["env"]["budget"] = BUDGET
    doc["torch_threads"] = 1
    (d / "config.yaml").write_text(yaml.safe_dump(doc))
    (d / "command.txt").write_text(f"python -m sweep.launch experiment={experiment} seed={seed}\n")
    (d / "status.json").write_text(json.dumps(status))
    for i, seconds in enumerate(finals):
        (d / "final" / f"label{i}").mkdir(parents=True)
        (d / "final" / f"label{i}" / "meta.json").write_text(json.dumps({"wall_time": seconds}))
    return d


def _done(wall, steps=50_000, cpu=EPYC, **extra):
    return {"state": "done", "steps": steps, "wall_time": wall, "cpu": cpu, **extra}


@pytest.fixture
def runs(tmp_path):
    for seed, wall in enumerate((600.0, 900.0, 1200.0)):
        _run(tmp_path, "wagner_boxplots", seed, _done(wall), finals=(20.0, 10.0))
    # still running, with a wall time that would dominate every aggregate if mixed in
    _run(tmp_path, "wagner_boxplots", 3, {"state": "running", "steps": 9_000, "wall_time": 1e5,
                                          "cpu": EPYC})  # fmt: skip
    _run(tmp_path, "wagner_boxplots", 4, {"state": "interrupted", "steps": 5, "cpu": EPYC})
    # the same experiment on a host with AMX, and a folder from before hosts were recorded
    _run(tmp_path, "wagner_boxplots", 5, _done(300.0, cpu=XEON))
    _run(tmp_path, "wagner_boxplots", 6, {"state": "done", "steps": 50_000, "wall_time": 700.0})
    # baselines: no steps, the paper row is the measured one
    for seed, agent in enumerate(("none", "lqg", "lqg_designed")):
        _run(tmp_path, "wagner_baselines", seed, _done(2.0, steps=0), agent=agent, finals=(4.0,))
    # a population of 10 members on one thread, renamed
    engine = {"name": "population", "precision": "bf16", "device": "cpu", "threads": 1,
              "members": 10}  # fmt: skip
    _run(tmp_path, "wagner_curves", 0, _done(3600.0, engine=engine), name="pop")
    return tmp_path


def _row(by_host, host_part, experiment, scale):
    (host,) = [h for h in by_host if host_part in h]
    (row,) = [r for r in by_host[host] if r.experiment == experiment and r.scale == scale]
    return row


def test_finished_runs_give_per_run_time_rates_and_cpu_hours(runs):
    by_host = costs.tables(costs.run_cost(r) for r in costs.find_runs(runs))
    row = _row(by_host, "EPYC", "wagner_boxplots", "quick")
    assert sorted(row.done) == [630.0, 930.0, 1230.0]  # wall_time + both final evaluations
    assert row.unfinished == {"interrupted": 1, "running": 1}  # counted, not in the times
    assert statistics.median(row.rates) == pytest.approx(50_000 / 900)
    assert sum(row.cpu_h) == pytest.approx(2790 / 3600)
    assert row.sweep_runs == 30 and row.sweep_cpu_h == pytest.approx(930 / 3600 * 30)
    assert row.two_cores_s == pytest.approx(930 * 30 / 2)
    # the other hosts are their own tables
    assert _row(by_host, "AMX", "wagner_boxplots", "quick").done == [300.0]
    assert _row(by_host, costs.NOT_RECORDED, "wagner_boxplots", "quick").done == [700.0]


def test_paper_rows_are_extrapolated_from_each_runs_steps_per_second(runs):
    by_host = costs.tables(costs.run_cost(r) for r in costs.find_runs(runs))
    paper = _row(by_host, "EPYC", "wagner_boxplots", "paper (extrapolated)")
    assert paper.extrapolated
    # 10⁶ steps at 50 000 / wall steps/s, plus the measured 30 s of final evaluations
    assert sorted(paper.done) == pytest.approx([12_030.0, 18_030.0, 24_030.0])
    assert paper.sweep_cpu_h == pytest.approx(18_030 / 3600 * 30)
    base = _row(by_host, "EPYC", "wagner_baselines", "paper (extrapolated)")
    assert base.done == [6.0, 6.0, 6.0] and base.sweep_runs == 3


def test_a_population_member_costs_its_share_of_the_process(runs):
    by_host = costs.tables(costs.run_cost(r) for r in costs.find_runs(runs))
    row = _row(by_host, "EPYC", "wagner_curves (pop)", "quick")
    assert row.setup == "population bf16 cpu, P=10" and row.cpu_h == [pytest.approx(0.1)]
    assert row.sweep_runs == 120  # launched as experiment=wagner_curves, whatever its name
    # 12 populations of an hour on two cores; one run alone takes its own hour
    assert row.two_cores_s == pytest.approx(120 * 0.1 * 3600 / 2)
    row.sweep_runs = 1
    assert row.two_cores_s == pytest.approx(3600)


def test_hosts_label_the_cpu_or_say_mixed_or_not_recorded():
    assert costs.host_of({}) == costs.NOT_RECORDED
    assert costs.host_of({"host": "vm"}) == costs.NOT_RECORDED
    assert costs.host_of({"cpu": EPYC}) == "AMD EPYC 7B12 (AVX2: avx2 fma; 2 cores)"
    mixed = costs.host_of({"cpu": EPYC, "launch_hosts": ["not recorded", "vm: X (AVX2)"]})
    assert mixed == "mixed: not recorded; vm: X (AVX2)"


def test_one_model_name_of_two_cpu_families_is_two_hosts(tmp_path):
    """ "AMD EPYC" names Zen 1 (family 23) and Zen 3 (family 25) alike; they ran the same
    viscous lane at ≈ 12 and ≈ 20 steps/s, so their rows must not be pooled."""
    zen1, zen3 = {**EPYC, "family": "23.1"}, {**EPYC, "family": "25.1"}
    assert costs.host_of({"cpu": zen3}) == "AMD EPYC 7B12, family 25.1 (AVX2: avx2 fma; 2 cores)"
    for seed, (cpu, wall) in enumerate([(zen1, 4000.0), (zen1, 4200.0), (zen3, 2500.0)]):
        _run(tmp_path, "wagner_boxplots", seed, _done(wall, cpu=cpu))
    by_host = costs.tables(costs.run_cost(r) for r in costs.find_runs(tmp_path))
    assert len(by_host) == 2
    assert _row(by_host, "family 23.1", "wagner_boxplots", "quick").done == [4000.0, 4200.0]
    assert _row(by_host, "family 25.1", "wagner_boxplots", "quick").done == [2500.0]


def test_the_cli_prints_one_markdown_table_per_host(runs, capsys):
    assert main(["costs", "--runs", str(runs), "--format", "md"]) == 0
    out = capsys.readouterr().out
    headings = re.findall(r"^\*\*Host: (.+)\*\*$", out, re.M)
    assert len(headings) == 3 and any("AMX: avx2 fma avx512f" in h for h in headings)
    header = "| " + " | ".join(costs.COLUMNS) + " |"
    assert out.count(header) == 3
    rows = [line for line in out.splitlines() if line.startswith("| wagner_boxplots | quick")]
    epyc = next(r.split(" | ") for r in rows if "2 interrupted" not in r and "1 running" in r)
    assert epyc[4:7] == ["3", "1 interrupted, 1 running", "16 min (10 min–20 min)"]
    assert "| wagner_boxplots | paper (extrapolated) |" in out and "| extrapolated |" in out
    assert main(["costs", "--runs", str(runs)]) == 0
    text = capsys.readouterr().out
    assert text.count("host: ") == 3 and "paper (extrapolated)" in text and "|" not in text


def test_no_runs_is_said_not_failed(tmp_path, capsys):
    assert main(["costs", "--runs", str(tmp_path)]) == 0
    assert "no run folders" in capsys.readouterr().out


def _sweep_size(experiment: str) -> int:
    """Runs of the experiment's command: its sweeper's parameters × the command's seeds."""
    doc = yaml.safe_load((ROOT / "conf/experiment" / f"{experiment}.yaml").read_text())
    params = ((doc.get("hydra") or {}).get("sweeper") or {}).get("params") or {}
    n = 1
    for values in params.values():
        n *= len(str(values).split(","))
    (command,) = {
        need.command for spec in FIGURES for need in spec.needs if need.experiment == experiment
    }
    seeds = re.search(r"seed=(\d+)-(\d+)", command)
    return n * (int(seeds[2]) - int(seeds[1]) + 1 if seeds else 1)


def test_sweep_sizes_match_the_experiments_in_conf():
    experiments = {need.experiment for spec in FIGURES for need in spec.needs}
    assert set(costs.SWEEP_RUNS) == experiments
    assert {e: _sweep_size(e) for e in experiments} == costs.SWEEP_RUNS
    assert sum(costs.SWEEP_RUNS[e] for e in experiments if e != "viscous_convergence") == 199


def test_durations_read_in_the_unit_that_fits():
    got = [costs.duration(s) for s in (42, 720, 3 * 3600 + 720, 4.5 * 86400, None)]
    assert got == ["42 s", "12 min", "3.2 h", "4.5 days", "—"]
