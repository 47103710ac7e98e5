"""Baseline controllers and the SB3-policy adapter, all with SB3's ``predict`` interface."""

from __future__ import annotations

from sweep.config_errors import check_choice
from sweep.controllers.base import (
    Controller,
    NoControl,
    PolicyController,
    Proportional,
    lift_index,
)
from sweep.controllers.lqg import LQGWeights, designed_lqg, paper_lqg

BASELINES = ("none", "lqg", "lqg_designed", "proportional")


def make_controller(name: str, lift_index: int = 2, gain: float = 0.5, **kwargs) -> Controller:
    """A baseline by name: none, lqg (the paper's K(z)), lqg_designed, proportional."""
    check_choice("baseline controller", name, BASELINES)
    if name == "none":
        return NoControl(lift_index)
    if name == "proportional":
        return Proportional(gain, lift_index)
    if name == "lqg":
        return paper_lqg(lift_index)
    return designed_lqg(LQGWeights(**kwargs), lift_index)


__all__ = [
    "BASELINES",
    "Controller",
    "NoControl",
    "PolicyController",
    "Proportional",
    "designed_lqg",
    "lift_index",
    "make_controller",
    "paper_lqg",
]
