import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

ROOT = Path(__file__).resolve().parents[1]
# One intra-op thread per test process: each xdist worker has a core, and two workers that
# each spin two threads on two cores make a small in-process training step ~20× slower.
torch.set_num_threads(1)


def launch(*args: str, timeout: float = 300, module: str = "sweep.launch"):
    """Run ``python -m sweep.launch ARGS`` in a subprocess (as a user would)."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1", "HYDRA_FULL_ERROR": "0"}
    return subprocess.run(
        [sys.executable, "-m", module, *args],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


@pytest.fixture
def runs(tmp_path):
    return tmp_path / "runs"
