"""Fault injection for the run-folder fault tests: the process kills itself at a chosen point.

``SWEEP_FAULT=<event>:<n>[:<signal>]`` (unset in normal use) sends ``signal`` (``KILL`` by
default, or ``TERM``, ``INT``, ``USR2``) to the process itself at the n-th occurrence
(1-based, counted in this process) of ``event``:

- ``write``: half-way through writing a file of the run folder (the temporary file holds
  half the bytes; nothing has been renamed yet);
- ``commit``: right after a checkpoint's marker is committed;
- ``eval``: during a checkpoint's evaluation (after its first evaluation disturbance);
- ``step``: at env step n of training (the counter is the global step, not occurrences);
- ``save``: inside a model's serialisation (``model.save`` into a :class:`SaveBuffer`:
  each write into one is an occurrence, so most land inside ``torch.save``).

The tests kill a run at many such points and compare the relaunched run with an
uninterrupted one; nothing else reads this variable.
"""

from __future__ import annotations

import io
import os
import signal
from collections import Counter

ENV = "SWEEP_FAULT"
_counts: Counter[str] = Counter()


def _plan() -> tuple[str, int, int] | None:
    spec = os.environ.get(ENV)
    if not spec:
        return None
    parts = spec.split(":")
    sig = getattr(signal, "SIG" + (parts[2] if len(parts) > 2 else "KILL"))
    return parts[0], int(parts[1]), int(sig)


def hit(event: str, step: int | None = None) -> None:
    """Count one ``event``; signal this process if it is the planned one."""
    plan = _plan()
    if plan is None or plan[0] != event:
        return
    if event == "step":
        fire = step == plan[1]
    else:
        _counts[event] += 1
        fire = _counts[event] == plan[1]
    if fire:
        os.kill(os.getpid(), plan[2])


class SaveBuffer(io.BytesIO):
    """The in-memory file a model is saved into; each write is a ``save`` event."""

    def write(self, b, /) -> int:
        hit("save")
        return super().write(b)
