"""Liska & Colonius' half-explicit integrating-factor Runge–Kutta scheme (IF-HERK, "A").

For the index-2 system (y = ω, z = f the surface traction)

    dy/dt = A y + r₁(y, t) + B₁ z,   0 = B₂ y − r₂(t),

with E(τ) = exp(τA) the exact integrating factor, the s = 3 stages are (c̃₀ = 0)

    Y_{i+1} = E(c̃_i h) y_k + h Σ_{j≤i} ã_{ij} E((c̃_i − c̃_{j−1})h) w_j,
    w_j = r₁(Y_j, t_k + c̃_{j−1}h) + B₁ z_j,
    B₂ Y_{i+1} = r₂(t_k + c̃_i h),      y_{k+1} = Y₄,

ã₁₁ = ½; ã₂₁ = √3/3, ã₂₂ = (3 − √3)/3; ã₃₁ = (3 + √3)/6, ã₃₂ = −√3/3, ã₃₃ = (3 + √3)/6;
c̃ = (½, 1, 1), so the stage factors are H₁ = H₂ = E(h/2), H₃ = I. Each stage's constraint
gives z_i through a Schur complement B₂ H_i B₁ (two distinct ones, S_H and S₀). The
scheme is second order; without viscosity its stability polynomial is 1 + z + z²/2 + z³/6
(that of RK3), whose imaginary-axis limit √3 bounds the advective CFL number. The exact
viscous factor damps the grid-scale modes and raises the limit (2.07 on the paper's grid,
where νΔt/Δx² = 0.133): ``stability_limit`` computes it from the amplification factor of
the scheme for central advection plus 5-point diffusion, over all 2-D Fourier modes and
directions.

The integrator only sees the roles of the system (``ConstrainedSystem``): the explicit
term, the half-step factor, and the projection onto the constraint. The y_{k+1} sum is
assembled as H₂[H₁y + hã₃₁H₁w₁ + hã₃₂w₂] + hã₃₃w₃, so a step costs four E(h/2)
applications, three explicit evaluations and three projections.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

SQ3 = math.sqrt(3.0)
A11 = 0.5
A21, A22 = SQ3 / 3.0, (3.0 - SQ3) / 3.0
A31, A32, A33 = (3.0 + SQ3) / 6.0, -SQ3 / 3.0, (3.0 + SQ3) / 6.0
C_TILDE = (0.5, 1.0, 1.0)


def amplification(za: np.ndarray, zd: np.ndarray) -> np.ndarray:
    """Amplification factor of one step for y′ = (λ_a + λ_d) y, za = hλ_a, zd = hλ_d
    (λ_d handled by the integrating factor, λ_a explicitly; no constraint)."""
    half = np.exp(0.5 * zd)
    a1 = half
    w1 = half * za
    y2 = a1 + A11 * w1
    r2 = za * y2
    y3 = half * (a1 + A21 * w1 + A22 * r2)
    p = half * (a1 + A31 * w1 + A32 * r2)
    return p + A33 * za * y3


def stability_limit(b: float, n_theta: int = 97) -> float:
    """Largest CFL number C = (|u| + |v|)Δt/Δx for which every Fourier mode of central
    advection (any direction) plus 5-point diffusion with b = νΔt/Δx² is non-growing."""
    theta = np.linspace(0.0, np.pi, n_theta)
    tx, ty = np.meshgrid(theta, theta, indexing="ij")
    zd = -2.0 * b * ((1.0 - np.cos(tx)) + (1.0 - np.cos(ty)))
    best = np.inf
    for share in np.linspace(0.0, 0.5, 11):
        lo, hi = 0.0, 10.0
        for _ in range(40):
            c = 0.5 * (lo + hi)
            za = -1j * c * (share * np.sin(tx) + (1.0 - share) * np.sin(ty))
            if np.max(np.abs(amplification(za, zd))) <= 1.0 + 1e-12:
                lo = c
            else:
                hi = c
        best = min(best, lo)
    return float(best)


class ConstrainedSystem(Protocol):
    """What the integrator needs from the physics (all fields on the node box)."""

    def explicit(
        self, omega: np.ndarray, psi: np.ndarray, t: float, out: np.ndarray, want_cfl: bool
    ) -> float:
        """r₁(ω, t) into ``out``; return the CFL number if asked."""

    def half_step(self, x: np.ndarray) -> np.ndarray:
        """E(h/2) x (a new array)."""

    def project(
        self, ystar: np.ndarray, t: float, kind: str
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return (Y, ψ(Y), g) with Y = Y* + M_kind g satisfying B₂Y = r₂(t) (Y* may be
        overwritten); M_H = E(h/2)B₁, M_0 = B₁; g is the multiplier times hã_ii."""

    def add_force(self, x: np.ndarray, g: np.ndarray, kind: str, scale: float) -> None:
        """x += scale · M_kind g."""


def ifherk_step(
    system: ConstrainedSystem,
    omega: np.ndarray,
    psi: np.ndarray,
    t: float,
    h: float,
    work: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Advance (ω, ψ) from t to t + h; return (ω, ψ, z, CFL).

    z is the last stage's multiplier (the surface traction on the fluid at t + h) and the
    CFL number is that of the first stage. ``work`` is a scratch array of the grid's shape.
    """
    r = work
    cfl = system.explicit(omega, psi, t, r, True)
    a1 = system.half_step(omega)  # H₁ y
    w1 = system.half_step(r)  # H₁ r₁(Y₁)
    ystar = a1 + (h * A11) * w1
    y2, psi2, g1 = system.project(ystar, t + C_TILDE[0] * h, "H")
    system.add_force(w1, g1, "H", 1.0 / (h * A11))  # w1 = H₁(r₁ + B₁z₁)

    system.explicit(y2, psi2, t + C_TILDE[0] * h, r, False)
    q = a1 + (h * A21) * w1
    q += (h * A22) * r
    p = a1 + (h * A31) * w1
    p += (h * A32) * r
    ystar = system.half_step(q)
    p = system.half_step(p)
    y3, psi3, g2 = system.project(ystar, t + C_TILDE[1] * h, "H")
    system.add_force(p, g2, "H", A32 / A22)

    system.explicit(y3, psi3, t + C_TILDE[1] * h, r, False)
    p += (h * A33) * r
    y, psi_new, g3 = system.project(p, t + C_TILDE[2] * h, "0")
    return y, psi_new, g3 / (h * A33), cfl
