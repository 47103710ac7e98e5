"""What an evaluated episode leaves: its record (docs/model.md §5) and the env spec's parts."""

from __future__ import annotations

from typing import Any

import numpy as np

RECORD_KEYS = ("seed", "return", "length", "cl_l1", "alpha_ddot_l1", "mean_abs_cl", "terminated")

__all__ = ["RECORD_KEYS", "_record", "split_spec"]


def split_spec(spec: dict[str, Any]) -> tuple[str, int, dict[str, Any]]:
    kw = dict(spec)
    return kw.pop("env", "wagner"), int(kw.pop("memory", 1)), kw


def _record(seed, ret, length, terminated, cols, tau) -> dict[str, Any]:
    rec = {
        "seed": seed,
        "return": float(ret),
        "length": int(length),
        "cl_l1": float(tau * np.abs(cols["c_L"]).sum()),
        "alpha_ddot_l1": float(tau * np.abs(cols["alpha_ddot"]).sum()),
        "mean_abs_cl": float(np.abs(cols["c_L"]).mean()),
        "terminated": bool(terminated),
    }
    if "power" in cols:
        rec["power_mean"] = float(np.mean(cols["power"]))
    return rec
