"""Aerodynamic loads from the immersed-boundary traction.

The multiplier f_k = (f_x̂, f_ŷ)_k is the force per unit length that the plate exerts on
the fluid at point k (body axes), so the force on the plate is F = −Σ_k f_k ds. With the
wind-tunnel axes (drag along the free stream (1, 0), lift up) and the body axes rotated
by α nose-up, F_D = F_x̂ cos α + F_ŷ sin α and F_L = −F_x̂ sin α + F_ŷ cos α; with
ρU²c/2 = ½:

    c_D = 2F_D,   c_L = 2F_L,   c_M = −2 Σ_k x̂_k F_ŷ,k ds  (about the midchord, nose-up +).

For a zero-thickness plate through the pivot no fictitious-force correction is needed.
The pressure jump is the normal traction, Δp_k = p_lower − p_upper = −f_ŷ,k (positive
when it pushes the plate up; same sign convention as ``sweep.aero``'s Δp), so
∫Δp dx̂ is the normal force. The raw IB traction carries a point-to-point
oscillation of a few per cent (largest next to the leading edge); ``smooth_pressure``
applies a ¼–½–¼ binomial filter whose end rows (¾–¼) keep Σ Δp_k exactly, so the smoothed
jump still integrates to the normal force; ``interpolate`` samples linearly at sensor
abscissae.
"""

from __future__ import annotations

import numpy as np


def force_coefficients(
    traction: np.ndarray, xhat: np.ndarray, ds: float, alpha: float
) -> tuple[float, float, float]:
    """(c_L, c_D, c_M) from the traction on the fluid (f_x̂,1..n, f_ŷ,1..n)."""
    n = xhat.size
    fxh = -ds * float(np.sum(traction[:n]))
    fyh_k = -ds * traction[n:]
    fyh = float(np.sum(fyh_k))
    ca, sa = np.cos(alpha), np.sin(alpha)
    c_d = 2.0 * (fxh * ca + fyh * sa)
    c_l = 2.0 * (-fxh * sa + fyh * ca)
    c_m = -2.0 * float(np.dot(xhat, fyh_k))
    return c_l, c_d, c_m


def pressure_jump(traction: np.ndarray) -> np.ndarray:
    """Raw Δp_k = p_lower − p_upper = −f_ŷ,k at the plate points."""
    n = traction.size // 2
    return -traction[n:]


def smooth_pressure(dp: np.ndarray) -> np.ndarray:
    """¼–½–¼ binomial smoothing of the pointwise Δp; ¾–¼ at the ends (conserves Σ Δp_k)."""
    out = np.empty_like(dp)
    out[1:-1] = 0.25 * dp[:-2] + 0.5 * dp[1:-1] + 0.25 * dp[2:]
    out[0] = 0.75 * dp[0] + 0.25 * dp[1]
    out[-1] = 0.75 * dp[-1] + 0.25 * dp[-2]
    return out


def interpolate(xhat: np.ndarray, values: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Linear interpolation of point values to abscissae x (constant beyond the end points)."""
    return np.interp(np.asarray(x, dtype=float), xhat, values)
