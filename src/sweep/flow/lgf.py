"""Lattice Green's function (LGF) of the 5-point Laplacian on the unbounded unit lattice.

G solves the lattice Poisson problem L G = δ (L the unit-spacing 5-point Laplacian,
δ the Kronecker delta at the origin) with G(0, 0) = 0 and logarithmic growth:

    G(m, n) = (1/2π) ∫₀^π [1 − cos(mθ) e^{−|n|σ(θ)}] / sinh σ(θ) dθ,  cosh σ = 2 − cos θ,

so that G(1, 0) = 1/4 and G(1, 1) = 1/π. Near entries (r = √(m² + n²) < ``r_far``) use a
composite Gauss–Legendre rule for this integral, vectorised over m and n (its panels
resolve the cos(mθ) oscillation; accuracy ≈ 1e−14). Far entries use the asymptotic
expansion (Martinsson & Rodin 2002; Liska & Colonius 2016, sign flipped for +L)

    G ≈ (1/2π)(ln r + γ + (3/2) ln 2) − P₄/(24π r⁶) − P₈/(480π r¹²),
    P₄ = m⁴ − 6m²n² + n⁴,  P₈ = 43m⁸ − 772m⁶n² + 1570m⁴n⁴ − 772m²n⁶ + 43n⁸,

whose truncation error is O(r⁻⁶) (≈ 3.5e−11 at r = 40, below 1e−13 beyond r = 120). The
free-space streamfunction of a grid vorticity field of spacing Δx is ψ = −Δx² (G ∗ ω)
(see ``poisson.py``). The table is dimensionless.
"""

from __future__ import annotations

import numpy as np

R_FAR_DEFAULT = 120.0


def lgf_asymptotic(m: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Far-field expansion of G(m, n) (valid for r ≫ 1; not used at the origin)."""
    m = np.asarray(m, dtype=float)
    n = np.asarray(n, dtype=float)
    r2 = m * m + n * n
    m2, n2 = m * m, n * n
    p4 = m2 * m2 - 6.0 * m2 * n2 + n2 * n2
    p8 = (
        43.0 * m2**4
        - 772.0 * m2**3 * n2
        + 1570.0 * m2**2 * n2**2
        - 772.0 * m2 * n2**3
        + 43.0 * n2**4
    )
    return (
        (0.5 * np.log(r2) + np.euler_gamma + 1.5 * np.log(2.0)) / (2.0 * np.pi)
        - p4 / (24.0 * np.pi * r2**3)
        - p8 / (480.0 * np.pi * r2**6)
    )


def lgf_integral(m: np.ndarray, n: np.ndarray, order: int = 16) -> np.ndarray:
    """G(m_a, n_b) on the tensor product of 1-D integer arrays m, n by quadrature.

    Returns an array of shape (len(m), len(n)). Composite Gauss–Legendre with ``order``
    nodes per panel and at least two panels per period of cos(m_max θ).
    """
    m = np.abs(np.asarray(m, dtype=float))
    n = np.abs(np.asarray(n, dtype=float))
    panels = int(max(64, 2 * (m.max(initial=0.0) + 1)))
    xg, wg = np.polynomial.legendre.leggauss(order)
    edges = np.linspace(0.0, np.pi, panels + 1)
    a, b = edges[:-1, None], edges[1:, None]
    theta = (0.5 * (b - a) * xg + 0.5 * (a + b)).ravel()
    weight = (0.5 * (b - a) * wg).ravel()
    sigma = np.arccosh(2.0 - np.cos(theta))
    w_s = weight / np.sinh(sigma)
    cos_m = np.cos(np.outer(m, theta))
    out = np.empty((m.size, n.size))
    total = w_s.sum()
    for k, nk in enumerate(n):
        out[:, k] = total - cos_m @ (w_s * np.exp(-nk * sigma))
    return out / (2.0 * np.pi)


def lgf_table(m_max: int, n_max: int, r_far: float = R_FAR_DEFAULT) -> np.ndarray:
    """G(m, n) for 0 ≤ m ≤ m_max, 0 ≤ n ≤ n_max (G is even in m and in n).

    Entries with r < ``r_far`` come from the integral, the others from the expansion.
    """
    m = np.arange(m_max + 1)
    n = np.arange(n_max + 1)
    mm, nn = np.meshgrid(m, n, indexing="ij")
    r = np.hypot(mm, nn)
    table = np.empty(mm.shape)
    far = r >= r_far
    if far.any():
        table[far] = lgf_asymptotic(mm[far], nn[far])
    near = ~far
    if near.any():
        # quadrature only over the rows/columns that contain near entries
        mi = int(np.max(np.where(near.any(axis=1))[0]))
        ni = int(np.max(np.where(near.any(axis=0))[0]))
        block = lgf_integral(m[: mi + 1], n[: ni + 1])
        sub = near[: mi + 1, : ni + 1]
        table[: mi + 1, : ni + 1][sub] = block[sub]
    table[0, 0] = 0.0
    return table


def lgf_full(m_max: int, n_max: int, r_far: float = R_FAR_DEFAULT) -> np.ndarray:
    """G(m, n) for −m_max ≤ m ≤ m_max, −n_max ≤ n ≤ n_max, shape (2m_max+1, 2n_max+1).

    Entry [m_max + m, n_max + n] holds G(m, n).
    """
    q = lgf_table(m_max, n_max, r_far)
    q = np.concatenate([q[:0:-1], q], axis=0)
    return np.concatenate([q[:, :0:-1], q], axis=1)
