"""Cartesian node grid of the viscous solver, in body-fixed coordinates.

Nodes sit at (x_i, y_j) = ((i − i₀)Δx, (j − j₀)Δx), so the pivot (midchord, origin) is a
node and the grid is mirror-symmetric about ŷ = 0 (needed for the α = 0 symmetry of c_L).
Vorticity ω and streamfunction ψ live on nodes; the velocity components live on the cell
edges (MAC staggering, nodes at the cell corners):

    u = ∂ψ/∂y at (x_i, y_j + Δx/2)      ("u-edges", shape (nx, ny − 1))
    v = −∂ψ/∂x at (x_i + Δx/2, y_j)     ("v-edges", shape (nx − 1, ny))

The node box covers the requested limits: x_min ≥ (−i₀)Δx is the largest node abscissa at or
below the lower limit, and similarly for the other sides (the paper's box
[−1.25, 1.5] × [−0.5, 0.5] at Δx = 0.015 becomes 185 × 69 nodes spanning
[−1.26, 1.5] × [−0.51, 0.51]). Arrays are indexed ``[i, j]`` (x first, y contiguous).
All lengths are in chords.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Grid:
    """Uniform node grid: ``nx × ny`` nodes of spacing ``dx``; node (i0, j0) is the origin."""

    dx: float
    nx: int
    ny: int
    i0: int
    j0: int

    @classmethod
    def from_box(
        cls,
        xlim: tuple[float, float],
        ylim: tuple[float, float],
        dx: float,
        symmetric_y: bool = True,
    ) -> Grid:
        """Smallest node grid with spacing ``dx`` covering ``xlim × ylim`` (origin on a node).

        With ``symmetric_y`` the y range is made symmetric about 0 (max of |ylim|).
        """
        if not (xlim[0] < 0 < xlim[1] and ylim[0] < 0 < ylim[1]):
            raise ValueError(f"the box must contain the pivot (origin); got {xlim} × {ylim}")
        eps = 1e-9
        i0 = math.ceil(-xlim[0] / dx - eps)
        i1 = math.ceil(xlim[1] / dx - eps)
        if symmetric_y:
            half = math.ceil(max(-ylim[0], ylim[1]) / dx - eps)
            j0, j1 = half, half
        else:
            j0 = math.ceil(-ylim[0] / dx - eps)
            j1 = math.ceil(ylim[1] / dx - eps)
        return cls(dx=float(dx), nx=i0 + i1 + 1, ny=j0 + j1 + 1, i0=i0, j0=j0)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.nx, self.ny)

    @property
    def size(self) -> int:
        return self.nx * self.ny

    @property
    def x(self) -> np.ndarray:
        """Node abscissae x_i, shape (nx,)."""
        return (np.arange(self.nx) - self.i0) * self.dx

    @property
    def y(self) -> np.ndarray:
        """Node ordinates y_j, shape (ny,)."""
        return (np.arange(self.ny) - self.j0) * self.dx

    @property
    def x_half(self) -> np.ndarray:
        """Mid-edge abscissae x_{i+½}, shape (nx − 1,)."""
        return self.x[:-1] + 0.5 * self.dx

    @property
    def y_half(self) -> np.ndarray:
        """Mid-edge ordinates y_{j+½}, shape (ny − 1,)."""
        return self.y[:-1] + 0.5 * self.dx

    def node_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """Meshgrids (X, Y) of the nodes, each of shape (nx, ny)."""
        return np.meshgrid(self.x, self.y, indexing="ij")

    def u_edge_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """Meshgrids of the u-edges (x_i, y_{j+½}), each of shape (nx, ny − 1)."""
        return np.meshgrid(self.x, self.y_half, indexing="ij")

    def v_edge_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """Meshgrids of the v-edges (x_{i+½}, y_j), each of shape (nx − 1, ny)."""
        return np.meshgrid(self.x_half, self.y, indexing="ij")

    @property
    def n_u(self) -> int:
        return self.nx * (self.ny - 1)

    @property
    def n_v(self) -> int:
        return (self.nx - 1) * self.ny


def laplacian(grid: Grid, psi: np.ndarray) -> np.ndarray:
    """5-point Laplacian L_h ψ = (ψ_{i±1,j} + ψ_{i,j±1} − 4ψ_{ij})/Δx² on interior nodes.

    Returns an array of the grid's shape whose outer ring is zero.
    """
    out = np.zeros_like(psi)
    out[1:-1, 1:-1] = (
        psi[2:, 1:-1] + psi[:-2, 1:-1] + psi[1:-1, 2:] + psi[1:-1, :-2] - 4.0 * psi[1:-1, 1:-1]
    ) / grid.dx**2
    return out
