"""P TD3 learners with stacked parameters: one forward/backward for all members.

Every layer of every network is one tensor with a leading member axis: weights
W (N, in, out) (the transpose of ``nn.Linear.weight``) and biases b (N, 1, out), so a
layer of all members is one ``torch.baddbmm``: y = b + x W with x (N, batch, in). The
actor and its target have N = P rows; the twin critics and their targets N = 2P (row p is
member p's Q₁, row P + p its Q₂). The loss that is differentiated is the sum of the
members' losses, whose gradient with respect to member p's parameters is member p's own.

One gradient step of member p is exactly SB3's ``TD3.train`` step (docs/model.md §4):

    ã = clip(π′(s′) + clip(ε, −c, c), −1, 1),  ε ~ N(0, σ²)
    y = r + γ (1 − d) min(Q₁′(s′, ã), Q₂′(s′, ã))
    L_Q = mean (Q₁(s, a) − y)² + mean (Q₂(s, a) − y)²     (one Adam over both critics)

and, every ``policy_delay``-th update of that member (its cumulative count),

    L_π = −mean Q₁(s, π(s)),   θ′ ← τ θ + (1 − τ) θ′  (critics and actor).

``precision="bf16"`` runs the matmuls in bfloat16 on bf16 copies of the weights while the
master weights, Adam state, losses and TD targets stay float32. Members that take no step
(or no actor step) are masked in Adam and in the Polyak average, never gathered, so the
shapes (and with them the floating-point order) do not depend on who trains.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import torch

from sweep.engines.population.adam import StackedAdam

PRECISIONS = ("fp32", "bf16")

Layers = list[tuple[torch.Tensor, torch.Tensor]]


@dataclass(frozen=True)
class TD3Settings:
    """SB3 TD3 update settings (the constructor arguments that shape ``train``)."""

    net_arch: tuple[int, ...] = (400, 300)
    learning_rate: float = 1e-3
    batch_size: int = 256
    tau: float = 0.005
    gamma: float = 0.98
    policy_delay: int = 2
    target_policy_noise: float = 0.1
    target_noise_clip: float = 0.5


def new_layers(n: int, sizes: list[int], device, requires_grad: bool) -> Layers:
    layers = []
    for d_in, d_out in itertools.pairwise(sizes):
        w = torch.zeros(n, d_in, d_out, device=device, requires_grad=requires_grad)
        b = torch.zeros(n, 1, d_out, device=device, requires_grad=requires_grad)
        layers.append((w, b))
    return layers


def flat(layers: Layers) -> list[torch.Tensor]:
    return [t for wb in layers for t in wb]


def mlp(x: torch.Tensor, layers: Layers, squash: bool, dtype: torch.dtype) -> torch.Tensor:
    """ReLU MLP of stacked members (tanh output when ``squash``), matmuls in ``dtype``."""
    h = x.to(dtype)
    last = len(layers) - 1
    for i, (w, b) in enumerate(layers):
        h = torch.baddbmm(b.to(dtype), h, w.to(dtype))
        if i < last:
            h = torch.relu(h)
    h = h.float()
    return torch.tanh(h) if squash else h


class PopulationTD3:
    """Stacked actor, twin critics and targets of P members, and their per-member Adams."""

    def __init__(
        self,
        n_members: int,
        obs_dim: int,
        action_dim: int,
        settings: TD3Settings,
        device: str | torch.device = "cpu",
        precision: str = "fp32",
    ) -> None:
        if precision not in PRECISIONS:
            raise ValueError(f"precision must be one of {PRECISIONS}, got {precision!r}")
        self.P, self.obs_dim, self.action_dim = n_members, obs_dim, action_dim
        self.s = settings
        self.device = torch.device(device)
        self.precision = precision
        self.dtype = torch.bfloat16 if precision == "bf16" else torch.float32
        a_sizes = [obs_dim, *settings.net_arch, action_dim]
        q_sizes = [obs_dim + action_dim, *settings.net_arch, 1]
        p = n_members
        self.actor = new_layers(p, a_sizes, self.device, True)
        self.critic = new_layers(2 * p, q_sizes, self.device, True)
        self.actor_target = new_layers(p, a_sizes, self.device, False)
        self.critic_target = new_layers(2 * p, q_sizes, self.device, False)
        members = np.arange(p)
        lr = settings.learning_rate
        self.actor_opt = StackedAdam(flat(self.actor), members, p, lr)
        self.critic_opt = StackedAdam(flat(self.critic), np.tile(members, 2), p, lr)
        self.n_updates = np.zeros(p, dtype=np.int64)  # SB3's _n_updates, per member
        self._target16: dict[str, Layers] = {}
        self.refresh_targets()

    # -- bf16 copies of the targets (refreshed only when the targets change) -------------
    def refresh_targets(self) -> None:
        if self.dtype == torch.float32:
            self._target16 = {"actor": self.actor_target, "critic": self.critic_target}
            return
        cast = [(w.to(self.dtype), b.to(self.dtype)) for w, b in self.actor_target]
        self._target16 = {
            "actor": cast,
            "critic": [(w.to(self.dtype), b.to(self.dtype)) for w, b in self.critic_target],
        }

    # -- forward passes ---------------------------------------------------------------------
    def act(self, obs: torch.Tensor) -> torch.Tensor:
        """Deterministic actions π(s) of every member, float32 master weights: obs (P, n, d)."""
        with torch.no_grad():
            return mlp(obs, self.actor, True, torch.float32)

    def _q(self, layers: Layers, obs: torch.Tensor, action: torch.Tensor, dtype) -> torch.Tensor:
        x = torch.cat([obs, action], dim=-1)
        return mlp(x.repeat(2, 1, 1), layers, False, dtype)  # (2P, n, 1)

    def targets(self, batch: dict[str, torch.Tensor], noise: torch.Tensor) -> torch.Tensor:
        """TD targets y (P, n, 1) in float32 from the target networks."""
        s = self.s
        with torch.no_grad():
            clipped = noise.clamp(-s.target_noise_clip, s.target_noise_clip)
            nxt = batch["next_obs"]
            a = (mlp(nxt, self._target16["actor"], True, self.dtype) + clipped).clamp(-1.0, 1.0)
            q = self._q(self._target16["critic"], nxt, a, self.dtype)
            q_min = torch.minimum(q[: self.P], q[self.P :])
            return batch["reward"] + batch["not_done"] * s.gamma * q_min

    # -- one gradient step of every member where ``train`` ---------------------------------
    def update(self, batch: dict[str, torch.Tensor], noise: torch.Tensor, train: np.ndarray):
        """One SB3 ``TD3.train`` gradient step for the members where ``train`` (P,) is true.

        ``batch``: obs, action, reward, next_obs, not_done, each (P, n, ·) on the device;
        ``noise``: the target-policy draws ε (P, n, action_dim) before clipping.
        """
        train = np.asarray(train, dtype=bool)
        if not train.any():
            return
        self.n_updates += train
        actor_step = train & (self.n_updates % self.s.policy_delay == 0)
        y = self.targets(batch, noise)
        q = self._q(self.critic, batch["obs"], batch["action"], self.dtype)
        critic_loss = ((q - y.repeat(2, 1, 1)) ** 2).mean(dim=(1, 2)).sum()
        grads = torch.autograd.grad(critic_loss, flat(self.critic))
        self.critic_opt.step(grads, train)
        if actor_step.any():
            obs = batch["obs"]
            pi = mlp(obs, self.actor, True, self.dtype)
            q1 = mlp(torch.cat([obs, pi], dim=-1), self.critic_q1(), False, self.dtype)
            actor_loss = -q1.mean(dim=(1, 2)).sum()
            grads = torch.autograd.grad(actor_loss, flat(self.actor))
            self.actor_opt.step(grads, actor_step)
            self.polyak(actor_step)

    def critic_q1(self) -> Layers:
        return [(w[: self.P], b[: self.P]) for w, b in self.critic]

    def polyak(self, mask: np.ndarray) -> None:
        """θ′ ← τ θ + (1 − τ) θ′ for the masked members (SB3's ``polyak_update``)."""
        tau = torch.as_tensor(np.where(mask, self.s.tau, 0.0), dtype=torch.float32)
        tau = tau.to(self.device, non_blocking=True)
        with torch.no_grad():
            for src, dst, reps in (
                (self.critic, self.critic_target, 2),
                (self.actor, self.actor_target, 1),
            ):
                t = tau.repeat(reps)
                for (w, b), (wt, bt) in zip(src, dst, strict=True):
                    for p, pt in ((w, wt), (b, bt)):
                        k = t.view(-1, 1, 1)
                        pt.mul_(1.0 - k).add_(p * k)
        self.refresh_targets()
