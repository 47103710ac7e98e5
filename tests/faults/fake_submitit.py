"""``python -m tests.faults.fake_submitit ARGS``: ``sweep.launch`` under a stand-in for
submitit's pre-timeout handler (SIGUSR2 → write ``requeued`` next to the runs, exit -1),
as on SLURM with the submitit launcher."""

import signal
import sys
from pathlib import Path

from sweep.launch import cli


def requeue(signum, frame):
    runs = next(a.split("=", 1)[1] for a in sys.argv if a.startswith("runs_dir="))
    (Path(runs) / "requeued").write_text(signal.Signals(signum).name)
    sys.exit(-1)  # what submitit's handler does after `scontrol requeue`


if __name__ == "__main__":
    signal.signal(signal.SIGUSR2, requeue)
    cli(sys.argv[1:])
