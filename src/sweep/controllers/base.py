"""One controller interface for baselines and trained policies (SB3's ``predict``).

``reset(n_envs)`` clears internal state for n_envs parallel episodes; ``predict(obs)``
takes a single observation (d,) or a batch (B, d) and returns ``(actions, None)`` with
actions of shape (1,) or (B, 1) in [−1, 1], exactly like an SB3 model's ``predict``.
Baselines read the newest lift observation at ``lift_index`` of the flat (stacked)
observation: the lift is entry 2 of each frame, the newest frame is last.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np


class Controller(Protocol):
    def reset(self, n_envs: int = 1) -> None: ...

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]: ...


def lift_index(frame_size: int, memory: int) -> int:
    """Index of the newest lift observation in a stacked observation (oldest frame first)."""
    return (memory - 1) * frame_size + 2


def _as_batch(observation: np.ndarray) -> tuple[np.ndarray, bool]:
    obs = np.asarray(observation)
    return (obs[None, :], True) if obs.ndim == 1 else (obs, False)


class LiftFeedback:
    """Base for baselines acting on the newest lift observation y (c_L / s_L)."""

    def __init__(self, lift_index: int = 2) -> None:
        self.lift_index = lift_index

    def reset(self, n_envs: int = 1) -> None:
        self.n_envs = n_envs

    def act(self, y: np.ndarray) -> np.ndarray:  # (B,) → (B,)
        raise NotImplementedError

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs, single = _as_batch(observation)
        a = np.clip(self.act(obs[:, self.lift_index].astype(np.float64)), -1.0, 1.0)
        a = a[:, None]
        return (a[0] if single else a), None


class NoControl(LiftFeedback):
    """a ≡ 0."""

    def act(self, y):
        return np.zeros_like(y)


class Proportional(LiftFeedback):
    """a_k = −K_p · y_k: proportional feedback on the (delayed, scaled) lift observation."""

    def __init__(self, gain: float, lift_index: int = 2) -> None:
        super().__init__(lift_index)
        self.gain = float(gain)

    def act(self, y):
        return -self.gain * y


class PolicyController:
    """Adapter giving an SB3 model (or anything with ``predict``) the ``reset`` method."""

    def __init__(self, model: Any) -> None:
        self.model = model

    def reset(self, n_envs: int = 1) -> None:
        pass

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return self.model.predict(observation, deterministic=deterministic)

    @classmethod
    def load(cls, path: Any, algorithm: str = "TD3") -> PolicyController:
        """The policy of a saved SB3 model (``model.zip`` or ``model_<step>.zip``)."""
        import stable_baselines3  # noqa: PLC0415 (only to read a saved policy)

        return cls(getattr(stable_baselines3, algorithm).load(path, device="cpu"))
