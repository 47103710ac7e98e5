"""Baseline controllers and the SB3-policy adapter, all with SB3's ``predict`` interface.

Each baseline is one class (or factory) plus one file in ``conf/agent/`` that names it in
``_target_``; ``sweep.cell.options.make_controller`` builds one by its option name.
"""

from __future__ import annotations

from sweep.controllers.base import (
    Controller,
    NoControl,
    PolicyController,
    Proportional,
    lift_index,
)
from sweep.controllers.lqg import LQGWeights, designed_lqg, lqg_designed, paper_lqg

__all__ = [
    "Controller",
    "LQGWeights",
    "NoControl",
    "PolicyController",
    "Proportional",
    "designed_lqg",
    "lift_index",
    "lqg_designed",
    "paper_lqg",
]
