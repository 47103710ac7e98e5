"""The classical (Wagner / Jones) POMDP of SPEC §2, batched, and its gymnasium env.

One step k (t_k = kτ, state x_k, action a_k ∈ [−1, 1]):

1. u_k = (ḧ_k, α̈_k) with α̈_k = a_k α̈_max;
2. c_L,k = C x_k + D u_k, the lift at t_k;
3. pressure jump at the sensors at t_k (Neumark);
4. x_{k+1} = A_d x_k + B_d u_k;
5. O_{k+1} = [α_{k+1}, α̇_{k+1}, c_L,k/s_L, extras at t_k], R_{k+1} = 1 − |c_L,k|/s_L;
6. terminated if |c_L,k| > s_L and ``terminate_on_lift``; truncated after n_steps.

Every output is linear in (x_k, u_k), so the next state and the whole observation come
from one product [x_k, u_k] @ M — one code path for B = 1 and B = 1000.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from sweep.aero.wagner import I_ADOT, I_AEFF, I_ALPHA, I_W1, I_W2, WagnerModel, WagnerParams
from sweep.batch import rows_times
from sweep.config_errors import check_choice
from sweep.envs.disturbances import make_disturbance
from sweep.envs.observations import (
    WAGNER_PRESSURE_SCALE,
    WAGNER_SENSORS,
    wagner_observation_set,
)
from sweep.envs.pomdp import FIDELITIES, check_action


@dataclass(frozen=True)
class WagnerEnvParams:
    """Everything that defines the classical POMDP (defaults: the paper's)."""

    disturbance: str = "smooth"
    obs: str = "no_wake"
    sensors: tuple[float, ...] = WAGNER_SENSORS
    fidelity: str = "paper"
    terminate_on_lift: bool = True
    n_steps: int = 200
    tau: float = 0.1
    alpha_ddot_max: float = 0.1
    lift_scale: float = 0.02
    pressure_scale: float = WAGNER_PRESSURE_SCALE

    def __post_init__(self) -> None:
        check_choice("fidelity", self.fidelity, FIDELITIES)
        object.__setattr__(self, "sensors", tuple(float(s) for s in self.sensors))

    def model_params(self) -> WagnerParams:
        code = self.fidelity == "authors_code"
        return WagnerParams(
            tau=self.tau,
            wake_input="held" if code else "zoh",
            pressure_factor="authors_code" if code else "paper",
            wake_c="authors_code" if code else "exact",
        )


@dataclass
class WagnerPOMDP:
    """Batched classical POMDP: ``reset(h_ddot)`` then ``step(actions)``; no randomness."""

    params: WagnerEnvParams = field(default_factory=WagnerEnvParams)

    def __post_init__(self) -> None:
        p = self.params
        self.model = WagnerModel(p.model_params())
        self.obs_set = wagner_observation_set(p.obs, p.sensors)
        self.disturbance = make_disturbance(
            p.disturbance, p.n_steps, p.tau, "n+1" if p.fidelity == "authors_code" else "n"
        )
        self._m = self._output_matrix()
        self.x = np.zeros((1, 6))
        self.k = 0

    def _output_matrix(self) -> np.ndarray:
        """M (8, 7 + d): [x_k, u_k] @ M = [x_{k+1}, c_L,k, O_{k+1}]."""
        p, mod = self.params, self.model
        n_obs = self.obs_set.size
        m = np.zeros((8, 7 + n_obs))
        m[:6, :6] = mod.ad.T
        m[6:, :6] = mod.bd.T
        m[:6, 6] = mod.c
        m[6:, 6] = mod.d
        obs = m[:, 7:]
        obs[:, 0] = m[:, I_ALPHA]
        obs[:, 1] = m[:, I_ADOT]
        obs[:, 2] = m[:, 6] / p.lift_scale
        if p.obs == "pressure":
            # Δp is linear in (x, u): probe it with unit vectors (exact, done once).
            eye = np.eye(8)
            dp = mod.pressure(eye[:, :6], eye[:, 6:], np.array(p.sensors))
            obs[:, 3:] = dp / p.pressure_scale
        elif p.obs == "full_wake":
            for j, i in enumerate((I_AEFF, I_W1, I_W2)):
                obs[i, 3 + j] = 1.0
        return m

    @property
    def obs_size(self) -> int:
        return self.obs_set.size

    def reset(self, h_ddot: np.ndarray) -> np.ndarray:
        """Start B episodes at rest with disturbance sequences h_ddot (B, n_steps)."""
        self.h_ddot = np.atleast_2d(np.asarray(h_ddot, dtype=float))
        b = self.h_ddot.shape[0]
        self.k = 0
        self._xu = np.zeros((b, 8))
        self._xu[:, :6] = self.model.initial_state(b)
        # Before the first step the "latest lift" is that of the rest state, C x_0 = 0.
        return rows_times(self._xu, self._m)[:, 7:]

    @property
    def state(self) -> np.ndarray:
        return self._xu[:, :6]

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, ...]:
        """Advance one agent step. actions (B,) already validated and clipped to [−1, 1].

        Returns obs O_{k+1} (B, d) float64, c_L,k (B,), reward (B,), the lift violation
        |c_L,k| > s_L (B,), and [x_k, u_k] (B, 8), the state and inputs at t_k.
        """
        p = self.params
        xu = self._xu
        xu[:, 6] = self.h_ddot[:, self.k]
        xu[:, 7] = actions * p.alpha_ddot_max
        y = rows_times(xu, self._m)
        before = xu.copy()
        cl = y[:, 6]
        xu[:, :6] = y[:, :6]
        self.k += 1
        reward = 1.0 - np.abs(cl) / p.lift_scale
        return y[:, 7:], cl, reward, np.abs(cl) > p.lift_scale, before


class WagnerEnv(gym.Env):
    """Gymnasium env of the classical POMDP (one episode; the batched core with B = 1).

    ``info`` of each step: t, c_L, alpha, alpha_dot, alpha_ddot, h_ddot, all at t_k (the
    instant whose lift the new observation carries).
    """

    metadata = {"render_modes": []}

    def __init__(self, **kwargs) -> None:
        super().__init__()
        self.params = WagnerEnvParams(**kwargs)
        self.core = WagnerPOMDP(self.params)
        n = self.core.obs_size
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (n,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.obs_names = self.core.obs_set.names
        self._a = np.zeros(1)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        h = self.core.disturbance.sample(self.np_random)
        obs = self.core.reset(h[None, :])
        return obs[0].astype(np.float32), {}

    def step(self, action):
        a = check_action(action, 1)
        obs, cl, reward, violation, before = self.core.step(a)
        k = self.core.k
        cl = float(cl[0])
        terminated = bool(violation[0]) and self.params.terminate_on_lift
        info = {
            "t": (k - 1) * self.params.tau,
            "c_L": cl,
            "alpha": before[0, I_ALPHA],
            "alpha_dot": before[0, I_ADOT],
            "alpha_ddot": before[0, 7],
            "h_ddot": before[0, 6],
        }
        return (
            obs[0].astype(np.float32),
            float(reward[0]),
            terminated,
            k >= self.params.n_steps,
            info,
        )
