"""``python -m sweep.flow`` writes t,c_L,c_D,c_M per solver step."""

from __future__ import annotations

import csv
import subprocess
import sys

import numpy as np


def test_cli_writes_loads_and_snapshots(tmp_path):
    out = tmp_path / "cl.csv"
    cmd = [sys.executable, "-m", "sweep.flow", "--alpha", "10", "--t-end", "0.12"]
    cmd += ["--dx", "0.03", "--dt", "0.012", "--xlim", "-0.8", "0.9", "--ylim", "-0.4", "0.4"]
    cmd += ["--alpha-ddot", "0.06:1", "--out", str(out), "--cache-dir", str(tmp_path)]
    cmd += ["--snapshots", "0.12", "--snapshot-dir", str(tmp_path)]
    subprocess.run(cmd, check=True, capture_output=True, timeout=120)
    with open(out) as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t", "c_L", "c_D", "c_M"]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (10, 4)
    assert np.allclose(np.diff(data[:, 0]), 0.012)
    assert np.all(data[2:, 1] > 0.3)  # lift at 10° after the impulsive start
    snap = np.load(tmp_path / "omega_t0.1200.npz")
    assert snap["omega"].shape == (snap["x"].size, snap["y"].size)
