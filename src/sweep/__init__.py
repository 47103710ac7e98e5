"""sweep: reproduce Beckers & Eldredge's deep-RL airfoil pitch control study.

Layers (dependencies point one way, docs/architecture.md): libraries (``flow``, ``aero``,
``envs``, ``controllers``) → ``evaluation`` → ``cell`` (config, options, compose) →
``ledger`` (the run session) → ``engines`` (``sb3``, ``population``) → entry points
(``launch``, ``evaluate``, ``demo``).

Importing ``sweep`` registers the gymnasium ids ``sweep/Wagner-v0`` and ``sweep/Viscous-v0``
(option names as in ``conf/``; ``gymnasium.make_vec("sweep/Viscous-v0", num_envs=B,
vectorization_mode="vector_entry_point", ...)`` gives the batched torch env).
"""

import gymnasium as _gym

__version__ = "0.1.0"

_OPTIONS = "sweep.cell.options"
if "sweep/Wagner-v0" not in _gym.registry:
    _gym.register("sweep/Wagner-v0", entry_point=f"{_OPTIONS}:wagner_entry")
if "sweep/Viscous-v0" not in _gym.registry:
    _gym.register(
        "sweep/Viscous-v0",
        entry_point=f"{_OPTIONS}:viscous_entry",
        vector_entry_point=f"{_OPTIONS}:viscous_vector_entry",
    )
