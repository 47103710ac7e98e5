"""The flat plate's surface points and its immersed-boundary operators.

The plate of unit chord lies on ŷ = 0, x̂ ∈ [−½, ½] in body coordinates (leading edge
x̂ = −½). It carries n collocation points at the midpoints of n equal panels,
x̂_k = −½ + (k + ½)/n, each of length ds = 1/n (ViscousFlow's ``Plate(1, ds)`` with
ds ≈ 1.4Δx gives the 48 points of the paper's grid).

Operators (δ_h = φ(x/Δx)φ(y/Δx)/Δx² the DDF, C: ψ ↦ (u, v) on the edges):

- interpolation E: u(X_k) = Σ_e u_e δ_h(x_e − X_k) Δx², so the constraint operator
  ``EC`` = E∘C maps nodal ψ to the velocity (u_1..u_n, v_1..v_n) at the points;
- regularization R = (ds/Δx²) Eᵀ spreads a traction f (force per unit length, on the fluid)
  to a force density on the edges, and the vorticity source is B₁f = curl(R f) = Cᵀ R f
  (Cᵀ is the discrete curl from edges to nodes), i.e. B₁ = (ds/Δx²)(E C)ᵀ.

Both are scipy CSR matrices on the flattened node index i·ny + j.

Kinematics: the plate pitches about the midchord with α̈ piecewise constant, so over a
time τ from (α, α̇): α(t + τ) = α + α̇τ + ½α̈τ², α̇(t + τ) = α̇ + α̈τ (``advance``; radians,
convective time, α positive nose-up).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .ddf import kernel
from .grid import Grid


def plate_points(n: int) -> tuple[np.ndarray, float]:
    """Body abscissae x̂_k of the n panel midpoints and the panel length ds = 1/n."""
    if n < 2:
        raise ValueError(f"the plate needs at least 2 points, got {n}")
    return -0.5 + (np.arange(n) + 0.5) / n, 1.0 / n


def advance(alpha: float, alpha_dot: float, alpha_ddot: float, tau: float) -> tuple[float, float]:
    """(α, α̇) after a time τ of constant α̈ (exact)."""
    return alpha + tau * (alpha_dot + 0.5 * tau * alpha_ddot), alpha_dot + tau * alpha_ddot


def curl_operator(grid: Grid) -> sp.csr_matrix:
    """C: nodal ψ ↦ stacked edge velocities [u (nx×(ny−1)); v ((nx−1)×ny)], flattened."""
    nx, ny, dx = grid.nx, grid.ny, grid.dx

    def d1(n: int) -> sp.csr_matrix:
        return sp.diags([-np.ones(n - 1), np.ones(n - 1)], [0, 1], shape=(n - 1, n)) / dx

    dy = sp.kron(sp.identity(nx), d1(ny))
    dxo = sp.kron(d1(nx), sp.identity(ny))
    return sp.vstack([dy, -dxo]).tocsr()


def interpolation_operator(grid: Grid, px: np.ndarray, py: np.ndarray, ddf: str) -> sp.csr_matrix:
    """E: stacked edge velocities ↦ (u_k, v_k) at the points (px, py), shape (2n, n_u + n_v).

    Weights φ((x_e − X_k)/Δx) φ((y_e − Y_k)/Δx) (the DDF times Δx²).
    """
    phi, half = kernel(ddf)
    dx = grid.dx
    n = px.size
    rows, cols, vals = [], [], []
    # (edge set, x of index 0, y of index 0, shape, column offset)
    sets = [
        (grid.x[0], grid.y_half[0], (grid.nx, grid.ny - 1), 0),
        (grid.x_half[0], grid.y[0], (grid.nx - 1, grid.ny), grid.n_u),
    ]
    for comp, (x0, y0, shape, offset) in enumerate(sets):
        for k in range(n):
            fi = (px[k] - x0) / dx
            fj = (py[k] - y0) / dx
            ii = np.arange(int(np.floor(fi - half)), int(np.ceil(fi + half)) + 1)
            jj = np.arange(int(np.floor(fj - half)), int(np.ceil(fj + half)) + 1)
            if ii[0] < 0 or jj[0] < 0 or ii[-1] >= shape[0] or jj[-1] >= shape[1]:
                raise ValueError("a plate point's DDF support leaves the grid; enlarge the box")
            w = np.outer(phi(ii - fi), phi(jj - fj))
            keep = w != 0.0
            gi, gj = np.meshgrid(ii, jj, indexing="ij")
            rows.append(np.full(int(keep.sum()), comp * n + k))
            cols.append(offset + gi[keep] * shape[1] + gj[keep])
            vals.append(w[keep])
    return sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
        shape=(2 * n, grid.n_u + grid.n_v),
    )


class SurfaceOperators:
    """Constraint operator EC (ψ ↦ point velocity) and B₁ (traction ↦ vorticity source).

    ``px, py``: point coordinates on the grid (body frame: (x̂_k, 0)); ``ds``: panel length.
    """

    def __init__(
        self, grid: Grid, px: np.ndarray, py: np.ndarray, ds: float, ddf: str, dtype=np.float64
    ):
        self.grid = grid
        self.n = px.size
        self.ds = ds
        e = interpolation_operator(grid, px, py, ddf)
        ec = (e @ curl_operator(grid)).tocsr()
        ec.eliminate_zeros()
        self.ec = ec.astype(dtype)
        self.b1 = (ec.T * (ds / grid.dx**2)).tocsr().astype(dtype)

    def point_velocity(self, psi: np.ndarray) -> np.ndarray:
        """(u_1..u_n, v_1..v_n) = E C ψ at the points, induced by the vorticity only."""
        return self.ec @ psi.ravel()

    def vorticity_source(self, f: np.ndarray) -> np.ndarray:
        """B₁ f on the node box, shape (nx, ny), for f = (f_x,1..n, f_y,1..n)."""
        return (self.b1 @ f).reshape(self.grid.shape)

    def b1_dense(self) -> np.ndarray:
        """The columns of B₁ as fields, shape (nx, ny, 2n)."""
        return self.b1.toarray().reshape(self.grid.nx, self.grid.ny, 2 * self.n)
