"""Viscous flow solver (placeholder docstring, replaced below)."""

from .forcing import NORMALISATIONS, PulseForcing, PulseParams
from .grid import Grid
from .params import SolverParams
from .solver import FlowState, PlateSolver, SolverDiverged, StepOutput

__all__ = [
    "NORMALISATIONS",
    "FlowState",
    "Grid",
    "PlateSolver",
    "PulseForcing",
    "PulseParams",
    "SolverDiverged",
    "SolverParams",
    "StepOutput",
]
