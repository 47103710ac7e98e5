"""``python -m analysis`` on partial data: exits 0, writes what it can, lists each missing
figure with the command that produces it (acceptance 2)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from analysis import figures

from . import fixture_runs as fx

ROOT = Path(__file__).resolve().parents[2]


def test_partial_data(run_tree, tmp_path):
    runs = tmp_path / "runs"
    for seed in (0, 1):  # two seeds of one training-curve cell
        src = fx.run_dir(run_tree, "wagner_curves", "wagner", "smooth", "pressure", 2, "td3", seed)
        shutil.copytree(src, runs / src.relative_to(run_tree))
    none = fx.run_dir(run_tree, "wagner_baselines", "wagner", "none", "no_wake", 1, "none", 0)
    shutil.copytree(none, runs / none.relative_to(run_tree))
    # a run that has just started and a foreign config must not stop anything
    fresh = fx.write_run(runs, "wagner_curves", "wagner", "smooth", "no_wake", 1, "td3", 0)
    (fresh / "evaluations.csv").write_text("step,eval_disturbance,episode_seed,return\n")
    (fresh / "config.yaml").write_text("cell: [unclosed\n")
    out = tmp_path / "figures"

    proc = subprocess.run(
        [sys.executable, "-m", "analysis", "--runs", str(runs), "--out", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    log = proc.stdout
    written = {p.name for p in out.iterdir()}
    assert {
        "summary.md", "summary.csv", "wagner_step_response.png", "wagner_step_response.pdf",
        "wagner_training_curves.png", "wagner_training_curves.pdf", "wagner_boxplots.png",
        "wagner_episodes.png",
    } <= written  # fmt: skip
    assert not any(n.startswith("viscous") for n in written)
    for name in written:
        assert f"wrote {out / name}" in log
    assert "wagner_training_curves: drawn from partial data" in log
    assert (
        "wagner_curves: env=wagner agent=td3 disturbance=smooth obs=pressure memory=2: "
        "seeds 2-9 (evaluations.csv)"
    ) in log
    assert "viscous_vorticity: not drawn" in log
    for spec in figures.FIGURES:
        if spec.name == "wagner_step_response":
            assert "wagner_step_response: drawn\n" in log
            continue
        block = log.split(f"\n{spec.name}: ", 1)[1].split("\n\n", 1)[0]
        assert "missing:" in block, spec.name
        for need in spec.needs:
            if need.experiment not in ("wagner_curves", "wagner_baselines"):
                assert f"produce with: {need.command}" in block, spec.name
    assert "drawing failed" not in log
    summary = (out / "summary.md").read_text()
    assert (
        "| wagner_curves | wagner | smooth | pressure | 2 | td3 | smooth | 120000 | 2 |" in summary
    )
