"""Baseline controllers and the SB3-policy adapter, all with SB3's ``predict`` interface.

Each baseline is one class (or factory) plus one file in ``conf/agent/`` that names it in
``_target_``; :func:`make_controller` builds one by its option name.
"""

from __future__ import annotations

from typing import Any

from sweep.controllers.base import (
    Controller,
    NoControl,
    PolicyController,
    Proportional,
    lift_index,
)
from sweep.controllers.lqg import LQGWeights, designed_lqg, lqg_designed, paper_lqg


def make_controller(name: str, lift_index: int = 2, **params: Any) -> Controller:
    """The baseline of ``conf/agent/<name>.yaml`` (none, lqg, lqg_designed, proportional,
    p025 …), its YAML parameters updated with ``params`` (e.g. ``gain=0.75``)."""
    from sweep.components import build, raw_option  # noqa: PLC0415

    node = {**raw_option("agent", name), **params}
    if node.get("trained"):
        raise ValueError(f"agent {name!r} is a learning agent, not a baseline controller")
    node.pop("label", None)  # may interpolate; not a parameter
    return build(node, lift_index=lift_index)


__all__ = [
    "Controller",
    "LQGWeights",
    "NoControl",
    "PolicyController",
    "Proportional",
    "designed_lqg",
    "lift_index",
    "lqg_designed",
    "make_controller",
    "paper_lqg",
]
