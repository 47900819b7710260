"""Readings: the conventions under which a printed equation is evaluated.

The paper mixes conventions, so every entry is evaluated under each
combination of

* ``track``: ``full`` (the paper's d is the track width, the distance between
  the contact points) or ``half`` (d is half of it);
* ``wheel_angles``: ``absolute`` (phi1, phi2 measured about the axle from the
  heading frame, what the equations use) or ``relative`` (measured from the
  body, what the text and the URDF joints say);
* ``torque``: ``zero``; ``random`` (random motor torques acting between body
  and wheel, the body receiving the reaction: what motors on the body do); or
  ``random-no-reaction`` (the same torques applied to the wheels from the
  ground frame, the body receiving nothing).

The *primary* reading is the physical one: d = track width, absolute wheel
angles, and random torques with the reaction where the printed equation has
inputs (torque symbols), zero torque where it has none.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

TRACK_READINGS = ("full", "half")
WHEEL_ANGLE_READINGS = ("absolute", "relative")
TORQUE_READINGS = ("zero", "random", "random-no-reaction")


@dataclass(frozen=True, order=True)
class Reading:
    """One combination of conventions (see the module docstring)."""

    track: str
    wheel_angles: str
    torque: str

    @property
    def name(self) -> str:
        """Short label, e.g. ``full/absolute/random``."""
        return f"{self.track}/{self.wheel_angles}/{self.torque}"

    def as_dict(self) -> dict[str, str]:
        """The reading as the JSON report writes it."""
        return {"track": self.track, "wheel_angles": self.wheel_angles, "torque": self.torque}


ALL_READINGS = tuple(Reading(*combo) for combo in product(TRACK_READINGS, WHEEL_ANGLE_READINGS, TORQUE_READINGS))


def primary_reading(has_inputs: bool) -> Reading:
    """The physical reading: full track, absolute angles, torques only where printed."""
    return Reading("full", "absolute", "random" if has_inputs else "zero")
