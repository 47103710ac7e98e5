"""Adam for stacked parameters, per member in every respect (step counts included).

Each parameter tensor has a leading *row* axis; row r belongs to member ``members[r]``
(the twin critics of member p are rows p and P + p). For a member that takes a step,
exactly torch's ``Adam`` (non-capturable path, ``amsgrad=False``, no weight decay):

    t ← t + 1,  m ← m + (1 − β₁)(g − m),  v ← β₂ v + (1 − β₂) g²,
    θ ← θ − (lr / (1 − β₁ᵗ)) · m / (√v / √(1 − β₂ᵗ) + ε).

A member that takes no step keeps θ, m, v and t bit for bit: its rows get the
coefficients (1 − β₁) → 0, β₂ → 1, (1 − β₂) → 0 and step size 0, so one fused pass serves
any subset of members without gathers or ``where``. The step counts live on the host
(they follow the schedule, which the host knows), so no step reads a device value.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch


class StackedAdam:
    """Per-member Adam over tensors whose leading axis stacks members (rows)."""

    def __init__(
        self,
        params: Sequence[torch.Tensor],
        members: np.ndarray,
        n_members: int,
        lr: float = 1e-3,
        betas: tuple[float, float] = (0.9, 0.999),
        eps: float = 1e-8,
    ) -> None:
        self.params = list(params)
        self.members = np.asarray(members, dtype=np.int64)  # (rows,) member of each row
        self.n_members = n_members
        self.lr, self.betas, self.eps = float(lr), betas, float(eps)
        self.exp_avg = [torch.zeros_like(p) for p in self.params]
        self.exp_avg_sq = [torch.zeros_like(p) for p in self.params]
        self.steps = np.zeros(n_members, dtype=np.int64)
        self.device = self.params[0].device

    def _row_coefficients(self, mask: np.ndarray) -> tuple[torch.Tensor, ...]:
        b1, b2 = self.betas
        safe = np.maximum(self.steps.astype(np.float64), 1.0)
        bc1 = 1.0 - b1**safe
        bc2_sqrt = np.sqrt(1.0 - b2**safe)
        step_size = np.where(mask, self.lr / bc1, 0.0)
        rows = self.members
        coef = np.stack(
            [
                np.where(mask, 1.0 - b1, 0.0)[rows],
                np.where(mask, b2, 1.0)[rows],
                np.where(mask, 1.0 - b2, 0.0)[rows],
                bc2_sqrt[rows],
                step_size[rows],
            ]
        )
        out = torch.as_tensor(coef, dtype=torch.float32).to(self.device, non_blocking=True)
        return tuple(c for c in out)

    def step(self, grads: Sequence[torch.Tensor], mask: np.ndarray) -> None:
        """One Adam step for the members where ``mask`` (n_members,) is true."""
        mask = np.asarray(mask, dtype=bool)
        if not mask.any():
            return
        self.steps += mask
        w1, b2, w2, bc2_sqrt, step_size = self._row_coefficients(mask)
        with torch.no_grad():
            for p, g, m, v in zip(self.params, grads, self.exp_avg, self.exp_avg_sq, strict=True):
                shape = (-1,) + (1,) * (p.dim() - 1)
                m.lerp_(g, w1.view(shape))
                v.mul_(b2.view(shape)).add_(g * g * w2.view(shape))
                denom = (v.sqrt() / bc2_sqrt.view(shape)).add_(self.eps)
                p.sub_(m / denom * step_size.view(shape))

    # -- per-member state (for SB3 checkpoints and resume) ---------------------------------
    def member_state(self, member: int) -> list[tuple[int, torch.Tensor, torch.Tensor]]:
        """(step, exp_avg rows, exp_avg_sq rows) of one member for every parameter."""
        rows = torch.as_tensor(np.flatnonzero(self.members == member), device=self.device)
        t = int(self.steps[member])
        return [
            (t, m[rows].cpu(), v[rows].cpu())
            for m, v in zip(self.exp_avg, self.exp_avg_sq, strict=True)
        ]

    def set_member_state(
        self, member: int, step: int, moments: Sequence[tuple[torch.Tensor, torch.Tensor]]
    ) -> None:
        rows = torch.as_tensor(np.flatnonzero(self.members == member), device=self.device)
        self.steps[member] = int(step)
        with torch.no_grad():
            for (m_new, v_new), m, v in zip(moments, self.exp_avg, self.exp_avg_sq, strict=True):
                m[rows] = m_new.to(m)
                v[rows] = v_new.to(v)
