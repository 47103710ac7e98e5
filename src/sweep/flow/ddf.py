"""Discrete delta functions δ_h(x, y) = φ(x/Δx) φ(y/Δx) / Δx² of the immersed boundary.

Both kernels satisfy the discrete moment conditions Σ_k φ(r − k) = 1 and
Σ_k (r − k) φ(r − k) = 0 for every shift r, so regularization conserves force and
interpolation is exact for constants and linear fields.

- ``"roma"`` (Roma, Peskin & Berger 1999), support |r| < 1.5:
  φ = (1 + √(1 − 3r²))/3 for |r| ≤ ½; (5 − 3|r| − √(1 − 3(1 − |r|)²))/6 for ½ ≤ |r| ≤ 3/2.
- ``"yang3"`` (Yang, Zhang, Li & Wang 2009, smoothed 3-point; ViscousFlow's default),
  support |r| < 2.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

SQ3 = np.sqrt(3.0)


def roma(r: np.ndarray) -> np.ndarray:
    """Roma's 3-point kernel φ(r) (dimensionless)."""
    a = np.abs(np.asarray(r, dtype=float))
    out = np.zeros_like(a)
    m1 = a <= 0.5
    m2 = (a > 0.5) & (a < 1.5)
    out[m1] = (1.0 + np.sqrt(1.0 - 3.0 * a[m1] ** 2)) / 3.0
    out[m2] = (5.0 - 3.0 * a[m2] - np.sqrt(np.maximum(1.0 - 3.0 * (1.0 - a[m2]) ** 2, 0.0))) / 6.0
    return out


def yang3(r: np.ndarray) -> np.ndarray:
    """Yang et al.'s smoothed 3-point kernel φ(r) (dimensionless)."""
    a = np.abs(np.asarray(r, dtype=float))
    out = np.zeros_like(a)
    m1 = a <= 1.0
    m2 = (a > 1.0) & (a < 2.0)
    x = a[m1]
    out[m1] = (
        17.0 / 48.0
        + SQ3 * np.pi / 108.0
        + x / 4.0
        - x**2 / 4.0
        + (1.0 - 2.0 * x) / 16.0 * np.sqrt(np.maximum(-12.0 * x**2 + 12.0 * x + 1.0, 0.0))
        - SQ3 / 12.0 * np.arcsin(np.clip(SQ3 / 2.0 * (2.0 * x - 1.0), -1.0, 1.0))
    )
    x = a[m2]
    out[m2] = (
        55.0 / 48.0
        - SQ3 * np.pi / 108.0
        - 13.0 * x / 12.0
        + x**2 / 4.0
        + (2.0 * x - 3.0) / 48.0 * np.sqrt(np.maximum(-12.0 * x**2 + 36.0 * x - 23.0, 0.0))
        + SQ3 / 36.0 * np.arcsin(np.clip(SQ3 / 2.0 * (2.0 * x - 3.0), -1.0, 1.0))
    )
    return out


KERNELS: dict[str, tuple[Callable[[np.ndarray], np.ndarray], float]] = {
    "roma": (roma, 1.5),
    "yang3": (yang3, 2.0),
}


def kernel(name: str) -> tuple[Callable[[np.ndarray], np.ndarray], float]:
    """(φ, half-support in cells) of the DDF called ``name``."""
    try:
        return KERNELS[name]
    except KeyError:
        raise ValueError(f"unknown DDF {name!r}; choose one of {sorted(KERNELS)}") from None
