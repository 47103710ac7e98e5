"""Observation sets: which sensors the agent reads, in which order, with which scaling.

Every set starts with the current α and α̇ and the latest available (delayed) lift
c_L/s_L; the extras are read at the same instant as the lift (SPEC §1–§3).
"""

from __future__ import annotations

from dataclasses import dataclass

from sweep.config_errors import ConfigError, check_choice

WAGNER_OBS = ("no_wake", "pressure", "full_wake")
VISCOUS_OBS = ("no_wake", "pressure")
WAGNER_SENSORS = (0.0, 0.25)  # two sensors determine both pressure parts (paper §3)
WAGNER_PRESSURE_SCALE = 0.01


@dataclass(frozen=True)
class ObservationSet:
    """Names of the observation vector's entries; ``extras`` follow (α, α̇, lift)."""

    name: str
    extras: tuple[str, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return ("alpha", "alpha_dot", "lift") + self.extras

    @property
    def size(self) -> int:
        return 3 + len(self.extras)


def wagner_observation_set(name: str, sensors: tuple[float, ...] = WAGNER_SENSORS):
    """The classical env's sets: ``no_wake``, ``pressure`` (Δp at ``sensors``), ``full_wake``."""
    check_choice("observation set for env=wagner", name, WAGNER_OBS)
    if name == "no_wake":
        return ObservationSet(name, ())
    if name == "pressure":
        return ObservationSet(name, tuple(f"dp@{x:g}" for x in sensors))
    return ObservationSet(name, ("alpha_eff", "wake_1", "wake_2"))


#: 7 sensors equally spaced over 30–70 % chord (paper text) or 20–80 % chord (authors' code)
VISCOUS_SENSORS = {
    "paper": tuple(round(-0.2 + 0.4 * i / 6, 12) for i in range(7)),
    "authors_code": tuple(round(-0.3 + 0.6 * i / 6, 12) for i in range(7)),
}


def viscous_observation_set(name: str, sensors: tuple[float, ...]) -> ObservationSet:
    """The viscous env's sets: ``no_wake`` (α, α̇, lift) and ``pressure`` (+ Δp at
    ``sensors``). ``full_wake`` does not exist here: the flow state is the whole vorticity
    field, which the paper could not train a policy on."""
    if name == "full_wake":
        raise ConfigError(
            "obs='full_wake' is not available for env=viscous: its state is the whole "
            "vorticity field, not a few wake states; allowed: " + ", ".join(VISCOUS_OBS)
        )
    check_choice("observation set for env=viscous", name, VISCOUS_OBS)
    if name == "no_wake":
        return ObservationSet(name, ())
    return ObservationSet(name, tuple(f"dp@{x:g}" for x in sensors))
