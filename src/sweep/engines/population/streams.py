"""Per-member random streams: a member's draws depend on its own seed only.

For member seed s (a resume checkpoint holds every stream's state, :meth:`MemberStreams.state`,
so a resumed member draws exactly what it would have drawn going on):

- ``env``: the disturbance generator, ``gymnasium.utils.seeding.np_random(s)``, exactly
  the gymnasium env's ``reset(seed=s)`` stream (one disturbance sequence per episode);
- ``action_space``: a ``Box(−1, 1)`` seeded with s, SB3's uniform warm-up actions;
- ``noise``: exploration noise N(0, σ²) (SB3 draws it from the global ``np.random``);
- ``replay``: replay indices, uniform over the filled buffer;
- ``target``: target-policy noise ε ~ N(0, σ̃²) (SB3 draws it from torch's global RNG).

The last three are independent children of ``SeedSequence([s, 7013])``. No draw is shared
between members, so changing another member's seed changes nothing here.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding

STREAM_KEY = 7013


class MemberStreams:
    def __init__(self, seed: int, action_dim: int = 1) -> None:
        self.seed = int(seed)
        self.env, _ = seeding.np_random(self.seed)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (action_dim,), np.float32)
        self.action_space.seed(self.seed)
        children = np.random.SeedSequence([self.seed, STREAM_KEY]).spawn(3)
        self.noise, self.replay, self.target = (np.random.default_rng(c) for c in children)

    def uniform_actions(self, n: int) -> np.ndarray:
        """n warm-up actions, as n calls of ``action_space.sample()`` would draw (float32)."""
        low, high = self.action_space.low, self.action_space.high
        u = self.action_space.np_random.uniform(low, high, size=(n, *low.shape))
        return u.astype(np.float32)[:, 0]

    def action_noise(self, std: float, shape: tuple[int, ...]) -> np.ndarray:
        return self.noise.normal(0.0, std, size=shape)

    def replay_indices(self, size: int, n: int) -> np.ndarray:
        return self.replay.integers(0, max(size, 1), size=n)

    def target_noise(self, std: float, shape: tuple[int, ...]) -> np.ndarray:
        return (self.target.standard_normal(shape, dtype=np.float32) * np.float32(std)).astype(
            np.float32
        )

    _GENERATORS = ("env", "noise", "replay", "target")

    def state(self) -> dict:
        """Every generator's state (plain data, picklable)."""
        out = {k: getattr(self, k).bit_generator.state for k in self._GENERATORS}
        out["action_space"] = self.action_space.np_random.bit_generator.state
        out["seed"] = self.seed
        return out

    def restore(self, state: dict) -> None:
        for k in self._GENERATORS:
            getattr(self, k).bit_generator.state = state[k]
        self.action_space.np_random.bit_generator.state = state["action_space"]
