"""Pitch kinematics from a piecewise-constant angular acceleration.

With α̈ constant over a step starting at (α, α̇): α(t + τ) = α + α̇τ + ½α̈τ²,
α̇(t + τ) = α̇ + α̈τ (radians, convective time). α is positive nose-up (clockwise).
"""

from __future__ import annotations


def advance(alpha: float, alpha_dot: float, alpha_ddot: float, tau: float) -> tuple[float, float]:
    """(α, α̇) after a time τ of constant α̈ (exact)."""
    return alpha + tau * (alpha_dot + 0.5 * tau * alpha_ddot), alpha_dot + tau * alpha_ddot
