"""Pieces both POMDPs share: the fidelity names and the action check (docs/model.md §1)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

#: ``paper`` follows the paper's text where its numbers allow; ``authors_code`` takes every
#: value from the authors' code (docs/model.md §7).
FIDELITIES = ("paper", "authors_code")


def check_action(action, n: int) -> np.ndarray:
    """Actions as float64 (n,), clipped to [−1, 1]; wrong shapes and NaNs are errors."""
    a = np.asarray(action, dtype=np.float64)
    if a.size != n or (a.ndim > 1 and a.shape != (n, 1)):
        raise ValueError(
            f"action must have shape ({n},) or ({n}, 1) (one value in [-1, 1] per episode); "
            f"got shape {a.shape}"
        )
    if n == 1:  # the gymnasium hot path: scalar checks are ~10x cheaper than ufuncs
        v = float(a.flat[0])
        if not math.isfinite(v):
            raise ValueError(f"action must be finite, got {v}")
        a = np.empty(1)
        a[0] = -1.0 if v < -1.0 else (1.0 if v > 1.0 else v)
        return a
    a = a.reshape(n)
    if not np.all(np.isfinite(a)):
        bad = np.flatnonzero(~np.isfinite(a))
        raise ValueError(f"actions must be finite; non-finite at episodes {bad[:10].tolist()}")
    return np.clip(a, -1.0, 1.0)


def no_disturbance(env: str = "wagner", n_steps: int = 200, tau: float = 0.1) -> Any:
    """No disturbance for either env: ḧ ≡ 0 (Wagner) or no force pulse (viscous)."""
    if env == "viscous":
        from sweep.envs.pulses import NoPulses  # noqa: PLC0415

        return NoPulses()
    from sweep.envs.disturbances import NoDisturbance  # noqa: PLC0415

    return NoDisturbance(n_steps, tau)
