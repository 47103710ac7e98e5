"""One replay buffer per member, preallocated on the device as one (P, capacity, ·) block.

A member's buffer is SB3's ``ReplayBuffer`` with ``handle_timeout_termination=True``: it
stores (s, a, r, s′) and the bootstrap mask 1 − d, where d is 1 only for a *termination*
(a truncation at the time limit bootstraps through: SB3 stores ``done`` and
``TimeLimit.truncated`` and samples done · (1 − timeout), which is the termination flag);
s′ of an episode's last step is the true last observation (SB3's
``terminal_observation``). It is a ring of ``capacity`` rows (SB3's ``buffer_size``); a
sample draws rows uniformly from the filled part.

Transitions arrive one episode at a time (one copy per member and episode), so the
collection loop never touches the device per step.
"""

from __future__ import annotations

import numpy as np
import torch

FIELDS = ("obs", "action", "reward", "next_obs", "not_done")


class PopulationReplayBuffer:
    def __init__(
        self, n_members: int, capacity: int, obs_dim: int, action_dim: int, device="cpu"
    ) -> None:
        self.P, self.capacity = n_members, int(capacity)
        self.device = torch.device(device)
        widths = {"obs": obs_dim, "action": action_dim, "reward": 1, "next_obs": obs_dim}
        widths["not_done"] = 1
        self.data = {
            k: torch.empty(n_members, self.capacity, w, device=self.device)
            for k, w in widths.items()
        }
        for t in self.data.values():
            t[:, 0] = 0.0  # what an empty member samples: finite, never used for learning
        self.pos = np.zeros(n_members, dtype=np.int64)
        self.size = np.zeros(n_members, dtype=np.int64)

    def add(self, p: int, rows: dict[str, np.ndarray]) -> None:
        """Append L transitions to member p's ring: arrays (L, width) in FIELDS."""
        n = len(rows["obs"])
        if n == 0:
            return
        if n > self.capacity:
            rows = {k: v[-self.capacity :] for k, v in rows.items()}
            self.pos[p] = (self.pos[p] + n - self.capacity) % self.capacity
            n = self.capacity
        start = int(self.pos[p])
        first = min(n, self.capacity - start)
        for k, t in self.data.items():
            src = torch.as_tensor(np.asarray(rows[k], dtype=np.float32).reshape(n, -1))
            src = src.to(self.device, non_blocking=True)
            t[p, start : start + first] = src[:first]
            if first < n:
                t[p, : n - first] = src[first:]
        self.pos[p] = (start + n) % self.capacity
        self.size[p] = min(self.capacity, self.size[p] + n)

    def sample(self, idx: np.ndarray) -> dict[str, torch.Tensor]:
        """Rows ``idx`` (P, n) of each member's buffer: tensors (P, n, width)."""
        i = torch.as_tensor(idx, dtype=torch.int64).to(self.device, non_blocking=True)
        m = torch.arange(self.P, device=self.device)[:, None]
        return {k: t[m, i] for k, t in self.data.items()}

    # -- a member's contents, oldest first (checkpoints) --------------------------------
    def member_rows(self, p: int) -> dict[str, np.ndarray]:
        """Member p's stored transitions, oldest first (numpy, on the host)."""
        size, pos = int(self.size[p]), int(self.pos[p])
        order = np.arange(size) if size < self.capacity else (pos + np.arange(size)) % size
        idx = torch.as_tensor(order, device=self.device)
        return {k: t[p, idx].cpu().numpy() for k, t in self.data.items()}

    def load_member(self, p: int, rows: dict[str, np.ndarray]) -> None:
        self.pos[p] = 0
        self.size[p] = 0
        self.add(p, rows)

    # -- a member's exact state (resume checkpoints) ------------------------------------
    def member_state(self, p: int) -> dict[str, np.ndarray]:
        """Member p's filled rows in storage order with its ring position and size: what
        :meth:`load_state` needs to put the ring back exactly (replay indices then draw the
        same rows)."""
        size = int(self.size[p])
        out = {k: t[p, :size].cpu().numpy() for k, t in self.data.items()}
        out["pos"] = np.array(self.pos[p])
        out["size"] = np.array(size)
        return out

    def load_state(self, p: int, state: dict[str, np.ndarray]) -> None:
        size = int(state["size"])
        for k, t in self.data.items():
            t[p, :size] = torch.as_tensor(np.asarray(state[k], dtype=np.float32)).to(self.device)
        self.pos[p], self.size[p] = int(state["pos"]), size
