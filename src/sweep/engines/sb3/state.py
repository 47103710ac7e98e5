"""What an SB3 TD3 or SAC run's resume checkpoint holds, and how it is put back exactly.

See :mod:`sweep.ledger.checkpoint` for where checkpoints are taken and how they commit.
``resume_<c>.zip`` is the SB3 model (networks, targets, Adam moments, ``_n_updates``,
``_episode_num``, ``num_timesteps``, ``_last_obs``; for SAC also the entropy coefficient
``log_ent_coef``, its Adam optimiser and ``target_entropy``), ``buffer_<c>.npz`` the replay
buffer's filled rows with ``pos`` and ``full``, and ``state_<c>.pkl`` every random state SB3
draws from plus the env generator's state before the reset that began the in-flight episode.
TD3's exploration noise draws from numpy's global generator, SAC's policy samples from
torch's; both are in ``state_<c>.pkl``. SAC's gSDE (``use_sde``) is refused at composition
(:func:`sweep.cell.config.check_ranges`): its noise matrix is drawn at each rollout start,
before the checkpoint, and is not in the model's state.
"""

from __future__ import annotations

import io
import pickle
import random
from typing import Any

import gymnasium as gym
import numpy as np

from sweep.ledger import faults

BUFFER_FIELDS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


class EpisodeStart(gym.Wrapper):
    """Record the env generator's state (and the seed) before every reset, so that the reset
    which began the in-flight episode can be replayed exactly (:func:`restore_state`)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.start: dict[str, Any] = {}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        rng = self.unwrapped._np_random
        self.start = {
            "rng": None if rng is None else rng.bit_generator.state,
            "seed": seed,
            "options": options,
        }
        return self.env.reset(seed=seed, options=options)


def episode_start(vec_env) -> EpisodeStart | None:
    """The :class:`EpisodeStart` wrapper inside an SB3 ``DummyVecEnv`` (None if absent)."""
    env = vec_env.envs[0]
    while not isinstance(env, EpisodeStart):
        if not hasattr(env, "env"):
            return None
        env = env.env
    return env


# -- the replay buffer, compact ------------------------------------------------------------
def buffer_bytes(rb) -> bytes:
    """The filled rows of an SB3 ``ReplayBuffer`` as an uncompressed ``.npz``."""
    n = rb.buffer_size if rb.full else rb.pos
    buf = io.BytesIO()
    arrays = {k: getattr(rb, k)[:n] for k in BUFFER_FIELDS}
    np.savez(buf, pos=rb.pos, full=rb.full, buffer_size=rb.buffer_size, **arrays)
    return buf.getvalue()


def load_buffer(rb, data: bytes) -> None:
    """Fill a freshly allocated buffer of the same capacity from :func:`buffer_bytes`."""
    with np.load(io.BytesIO(data)) as z:
        if int(z["buffer_size"]) != rb.buffer_size:
            raise ValueError(f"buffer capacity {int(z['buffer_size'])} != {rb.buffer_size}")
        for k in BUFFER_FIELDS:
            rows = z[k]
            getattr(rb, k)[: len(rows)] = rows
        rb.pos, rb.full = int(z["pos"]), bool(z["full"])


# -- random states ---------------------------------------------------------------------------
def capture_state(model) -> dict[str, Any]:
    import torch

    return {
        "python_random": random.getstate(),
        "numpy_global": np.random.get_state(),  # noqa: NPY002 (SB3 samples from it)
        "torch": torch.get_rng_state(),
        "action_space": model.action_space.np_random.bit_generator.state,
        "episode_start": None if (rec := episode_start(model.env)) is None else dict(rec.start),
        "last_obs": np.array(model._last_obs, copy=True),
    }


def restore_state(model, state: dict[str, Any]) -> None:
    """Put every generator back and replay the reset of the in-flight episode."""
    import torch

    vec = model.env
    start = state["episode_start"]
    rec = episode_start(vec)
    if start is not None and rec is not None:
        if start["rng"] is not None:
            rng = np.random.Generator(np.random.PCG64())
            rng.bit_generator.state = start["rng"]
            rec.unwrapped._np_random = rng
        vec._seeds = [start["seed"]]
        vec._options = [start["options"] or {}]
        obs = vec.reset()
        if not np.array_equal(obs, state["last_obs"]):
            raise RuntimeError("replaying the in-flight episode's reset gave another observation")
        model._last_obs = obs
    # without the wrapper the env restarts from a fresh reset: the resume is not exact
    random.setstate(state["python_random"])
    np.random.set_state(state["numpy_global"])  # noqa: NPY002
    torch.set_rng_state(state["torch"])
    model.action_space.np_random.bit_generator.state = state["action_space"]


def checkpoint_files(model, names: dict[str, str]) -> dict[str, bytes]:
    """The resume checkpoint's files of an SB3 model (``names``: role → file name)."""
    mbuf = faults.SaveBuffer()
    model.save(mbuf)
    return {
        names["model"]: mbuf.getvalue(),
        names["buffer"]: buffer_bytes(model.replay_buffer),
        names["state"]: pickle.dumps(capture_state(model)),
    }
