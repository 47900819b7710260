"""Readings of a user's equations: the paper's three conventions plus the pitch sign and the wheel order.

A reading fixes how the user's symbols map onto wip_pin's physical ones:

* ``track``, ``wheel_angles``, ``torque``: as for the paper
  (:mod:`wip_pin.paper.readings`): d the full track or half of it; phi1,
  phi2 absolute (about the axle, from the heading frame) or relative to the
  body; motor torques zero, with their reaction on the body, or without;
* ``pitch``: ``forward`` (alpha > 0 tilts the centre of mass forward,
  wip_pin's) or ``backward`` (the user's alpha is minus wip_pin's);
* ``wheel1``: ``left`` (wip_pin's: phi1, tau1 belong to the left wheel) or
  ``right`` (phi1, tau1 are the right wheel's).

A user fixes any of them with :func:`wip_pin.equations.conventions`; the
others are left open and every value is tried.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

from wip_pin.paper.readings import TORQUE_READINGS, TRACK_READINGS, WHEEL_ANGLE_READINGS
from wip_pin.paper.readings import Reading as PaperReading

PITCH_READINGS = ("forward", "backward")
WHEEL1_READINGS = ("left", "right")

#: Values of each field, in order (the first is wip_pin's physical convention).
FIELD_VALUES: dict[str, tuple[str, ...]] = {
    "track": TRACK_READINGS,
    "wheel_angles": WHEEL_ANGLE_READINGS,
    "torque": TORQUE_READINGS,
    "pitch": PITCH_READINGS,
    "wheel1": WHEEL1_READINGS,
}
FIELDS = tuple(FIELD_VALUES)

_TORQUE_WORDS = {
    "zero": "no torque",
    "random": "torques reacting on the body",
    "random-no-reaction": "torques without reaction on the body",
}


@dataclass(frozen=True, order=True)
class EquationReading:
    """One combination of conventions (see the module docstring)."""

    track: str
    wheel_angles: str
    torque: str
    pitch: str
    wheel1: str

    @property
    def name(self) -> str:
        """Short label, e.g. ``full/absolute/random/forward/left``."""
        return "/".join(getattr(self, f) for f in FIELDS)

    @property
    def paper(self) -> PaperReading:
        """The paper's reading with the same track, wheel angles and torque."""
        return PaperReading(self.track, self.wheel_angles, self.torque)

    def as_dict(self) -> dict[str, str]:
        """The reading as the JSON report writes it."""
        return {f: getattr(self, f) for f in FIELDS}


ALL_EQUATION_READINGS = tuple(EquationReading(*combo) for combo in product(*FIELD_VALUES.values()))


def primary_equation_reading(has_inputs: bool) -> EquationReading:
    """wip_pin's physical reading: full track, absolute angles, torques with reaction where inputs appear."""
    return EquationReading("full", "absolute", "random" if has_inputs else "zero", "forward", "left")


def representative(reading: EquationReading, fields: set[str]) -> EquationReading:
    """The reading whose result stands for ``reading`` when only ``fields`` matter."""
    base = ALL_EQUATION_READINGS[0]
    return EquationReading(*(getattr(reading if f in fields else base, f) for f in FIELDS))


def describe(readings: list[EquationReading], allowed: list[EquationReading]) -> str:
    """Words for a set of readings among the allowed ones ("all", "absolute wheel angles", ..., "none")."""
    chosen = set(readings)
    if not chosen:
        return "none"
    if chosen == set(allowed):
        return "all"
    values = {f: sorted({getattr(r, f) for r in chosen}, key=FIELD_VALUES[f].index) for f in FIELDS}
    allowed_values = {f: {getattr(r, f) for r in allowed} for f in FIELDS}
    whole = {EquationReading(*combo) for combo in product(*values.values())} & set(allowed)
    if whole != chosen:
        return f"{len(chosen)} of {len(allowed)} readings (see the JSON report)"
    words = []
    for f in FIELDS:
        if set(values[f]) == allowed_values[f]:
            continue
        if f == "track":
            words.append("d = " + " or ".join("track" if v == "full" else "half-track" for v in values[f]))
        elif f == "wheel_angles":
            words.append(" or ".join(values[f]) + " wheel angles")
        elif f == "torque":
            words.append(" or ".join(_TORQUE_WORDS[v] for v in values[f]))
        elif f == "pitch":
            words.append("pitch " + " or ".join(values[f]))
        else:
            words.append("wheel 1 = " + " or ".join(values[f]))
    return ", ".join(words) or "all"
