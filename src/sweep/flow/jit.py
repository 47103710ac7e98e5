"""Fused loop for the nonlinear term, compiled with numba if it is installed.

``advect`` computes exactly what the numpy path of ``advection.py`` computes (same
formulas; round-off may differ) in one pass over memory: ≈ 20 µs instead of ≈ 140 µs on
the paper's grid. Without numba the numpy path is used; ``HAVE_NUMBA`` tells which is
active. (A numba version of the separable integrating factor was slower than
``scipy.ndimage.correlate1d``, which folds the symmetric taps, so it is not used.)
"""

from __future__ import annotations

import numpy as np

try:  # pragma: no cover - exercised through the solver either way
    from numba import njit

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    HAVE_NUMBA = False

    def njit(*args, **kwargs):  # type: ignore[no-redef]
        def wrap(f):
            return f

        return wrap


@njit(cache=True)
def advect(omega, psi, ca, sa, ad, xs, ys, inv2dx, invdx, ux, vy, out, want_cfl):  # noqa: C901 (one numba kernel: the stencil branches stay inline)
    """N = −∇·(ω û) at interior nodes (see ``advection.py``); returns max(|û_x|+|û_y|)/Δx.

    ux: work array (nx − 1, ny) for û_x at (i+½, j); vy: (nx, ny − 1) for û_y at (i, j+½).
    """
    nx, ny = omega.shape
    for i in range(nx - 1):
        for j in range(1, ny - 1):
            u0 = psi[i, j + 1] - psi[i, j - 1]
            u1 = psi[i + 1, j + 1] - psi[i + 1, j - 1]
            ux[i, j] = 0.5 * (u0 + u1) * inv2dx + ca - ad * ys[j]
    for i in range(1, nx - 1):
        for j in range(ny - 1):
            v0 = psi[i - 1, j] - psi[i + 1, j]
            v1 = psi[i - 1, j + 1] - psi[i + 1, j + 1]
            vy[i, j] = 0.5 * (v0 + v1) * inv2dx + sa + ad * xs[i]
    cfl = 0.0
    if want_cfl:
        for i in range(1, nx - 1):
            for j in range(1, ny - 1):
                c = abs(ux[i - 1, j]) + abs(ux[i, j]) + abs(vy[i, j - 1]) + abs(vy[i, j])
                if c > cfl:
                    cfl = c
        cfl *= 0.5 * invdx
    for i in range(1, nx - 1):
        for j in range(1, ny - 1):
            w = omega[i, j]
            fe = ux[i, j] * 0.5 * (w + omega[i + 1, j])
            fw = ux[i - 1, j] * 0.5 * (omega[i - 1, j] + w)
            fn = vy[i, j] * 0.5 * (w + omega[i, j + 1])
            fs = vy[i, j - 1] * 0.5 * (omega[i, j - 1] + w)
            out[i, j] = (fw - fe + fs - fn) * invdx
    for j in range(ny):
        out[0, j] = 0.0
        out[nx - 1, j] = 0.0
    for i in range(nx):
        out[i, 0] = 0.0
        out[i, ny - 1] = 0.0
    return cfl


def warm_up() -> None:
    """Compile (or load from numba's cache) the kernel on a tiny grid."""
    if not HAVE_NUMBA:
        return
    a = np.zeros((6, 5))
    advect(
        a,
        a,
        1.0,
        0.0,
        0.0,
        np.zeros(6),
        np.zeros(5),
        1.0,
        1.0,
        np.zeros((5, 5)),
        np.zeros((6, 4)),
        np.zeros((6, 5)),
        True,
    )
