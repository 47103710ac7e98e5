"""The population's progress: members done, aggregate env steps/s and ETA.

A tqdm bar over the members' summed env steps on a terminal; log lines every
``interval`` seconds otherwise (``mode``: auto | bar | log | off, as ``progress``).
"""

from __future__ import annotations

import logging
import sys
import time
from collections.abc import Sequence

log = logging.getLogger("sweep.engines.population")


class PopulationProgress:
    def __init__(
        self, totals: Sequence[int], start: Sequence[int], mode: str = "auto", interval=60.0
    ) -> None:
        self.n = len(totals)
        self.total, self.start = int(sum(totals)), int(sum(start))
        self.done_members = 0
        self.interval = interval
        if mode == "auto":
            mode = "bar" if sys.stderr.isatty() else "log"
        self.mode = mode
        self.t0 = self._t_last = time.perf_counter()
        self.steps = self.start
        self.bar = None
        if mode == "bar":
            from tqdm.auto import tqdm

            self.bar = tqdm(
                total=self.total,
                initial=self.start,
                unit="step",
                desc="population",
                dynamic_ncols=True,
                smoothing=0.05,
            )

    def rate(self) -> float:
        return (self.steps - self.start) / max(time.perf_counter() - self.t0, 1e-9)

    def member_done(self) -> None:
        self.done_members += 1

    def text(self) -> str:
        rate = self.rate()
        eta = (self.total - self.steps) / rate if rate > 0 else float("inf")
        return (
            f"{self.done_members}/{self.n} members done, {self.steps}/{self.total} steps, "
            f"{rate:.0f} steps/s, ETA {eta:.0f} s"
        )

    def update(self, steps: Sequence[int]) -> None:
        new = int(sum(steps))
        if self.bar is not None:
            self.bar.update(new - self.steps)
            self.steps = new
            self.bar.set_postfix(members=f"{self.done_members}/{self.n}", refresh=False)
            return
        self.steps = new
        now = time.perf_counter()
        if self.mode == "log" and now - self._t_last >= self.interval:
            log.info("population: %s", self.text())
            self._t_last = now

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self.mode == "log":
            log.info("population: %s", self.text())
