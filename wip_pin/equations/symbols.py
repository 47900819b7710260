"""The symbols an equation file may use, with their meaning, units and rates.

Names follow the paper's (Gajbhiye, Banavar & Delgado) and wip_pin's
conventions; a user maps their own names onto them with
:func:`wip_pin.equations.symbols` (``M, L = symbols(M="m_b", L="b")``).
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass


@dataclass(frozen=True)
class SymbolInfo:
    """One symbol of wip_pin.equations.

    Attributes:
        name: Canonical name.
        kind: ``parameter``, ``coordinate``, ``rate``, ``acceleration``,
            ``torque``, ``momentum``, ``momentum_rate``.
        meaning: What it is, in words (with its units).
    """

    name: str
    kind: str
    meaning: str


_PARAMETERS = {
    "m_b": "body mass [kg]",
    "b": "distance from the axle to the body's centre of mass [m]",
    "r": "wheel radius [m]",
    "d": "track width: distance between the contact points [m] (or half of it, see the track convention)",
    "m_W": "mass of one wheel [kg]",
    "I_Bxx": "body roll inertia about its centre of mass [kg m^2]",
    "I_Byy": "body pitch inertia about its centre of mass [kg m^2]",
    "I_Bzz": "body yaw inertia about its centre of mass [kg m^2]",
    "I_Wyy": "one wheel's inertia about its axle [kg m^2]",
    "I_Wzz": "one wheel's inertia about a diameter [kg m^2]",
    "g": "gravity [m s^-2]",
}

_COORDINATES = {
    "x": "axle midpoint, world x [m]",
    "y": "axle midpoint, world y [m]",
    "theta": "heading, counter-clockwise seen from above [rad]",
    "alpha": "pitch, > 0 tilting the centre of mass forward [rad]",
    "phi1": "wheel 1 angle (left; absolute or relative, see the conventions) [rad]",
    "phi2": "wheel 2 angle (right) [rad]",
}

SYMBOLS: dict[str, SymbolInfo] = {}
#: Canonical name -> the canonical name of its time derivative.
RATE_OF: dict[str, str] = {}

for _name, _meaning in _PARAMETERS.items():
    SYMBOLS[_name] = SymbolInfo(_name, "parameter", _meaning)
for _name, _meaning in _COORDINATES.items():
    SYMBOLS[_name] = SymbolInfo(_name, "coordinate", _meaning)
    SYMBOLS[_name + "_dot"] = SymbolInfo(_name + "_dot", "rate", f"rate of {_name}")
    SYMBOLS[_name + "_ddot"] = SymbolInfo(_name + "_ddot", "acceleration", f"acceleration of {_name}")
    RATE_OF[_name] = _name + "_dot"
    RATE_OF[_name + "_dot"] = _name + "_ddot"
SYMBOLS["v"] = SymbolInfo("v", "rate", "forward speed of the axle midpoint along the heading [m s^-1]")
SYMBOLS["v_dot"] = SymbolInfo("v_dot", "acceleration", "rate of v [m s^-2]")
RATE_OF["v"] = "v_dot"
SYMBOLS["tau1"] = SymbolInfo(
    "tau1", "torque", "motor torque on wheel 1 (body takes the reaction, see conventions) [N m]"
)
SYMBOLS["tau2"] = SymbolInfo("tau2", "torque", "motor torque on wheel 2 [N m]")
SYMBOLS["p1"] = SymbolInfo("p1", "momentum", "nonholonomic momentum along the rolling generator (xi_1)_Q [kg m^2 s^-1]")
SYMBOLS["p2"] = SymbolInfo("p2", "momentum", "nonholonomic momentum along the turning generator (xi_2)_Q [kg m^2 s^-1]")
SYMBOLS["p1_dot"] = SymbolInfo("p1_dot", "momentum_rate", "rate of p1 along the motion [kg m^2 s^-2]")
SYMBOLS["p2_dot"] = SymbolInfo("p2_dot", "momentum_rate", "rate of p2 along the motion [kg m^2 s^-2]")
RATE_OF["p1"] = "p1_dot"
RATE_OF["p2"] = "p2_dot"

#: The rates of the six coordinates, in order (x_dot ... phi2_dot).
RATES = tuple(name + "_dot" for name in _COORDINATES)
COORDINATES = tuple(_COORDINATES)
PARAMETERS = tuple(_PARAMETERS)

#: Symbols whose value depends on the motor torques applied (the torque reading).
TORQUE_DEPENDENT = frozenset(
    {name for name, info in SYMBOLS.items() if info.kind in ("acceleration", "torque", "momentum_rate")}
)


def fields_of(names: set[str]) -> set[str]:
    """Reading fields (see :mod:`wip_pin.equations.readings`) that symbols with these names depend on."""
    fields = set()
    if "d" in names:
        fields.add("track")
    if any(n.startswith(("phi1", "phi2")) for n in names):
        fields |= {"wheel_angles", "wheel1"}
    if any(n.startswith("alpha") for n in names):
        fields.add("pitch")
    if names & {"tau1", "tau2"}:
        fields.add("wheel1")
    if names & TORQUE_DEPENDENT:
        fields.add("torque")
    return fields


def unknown_symbol_message(name: str) -> str:
    """Why ``name`` is not a symbol, with the closest valid names."""
    close = difflib.get_close_matches(name, list(SYMBOLS), n=3, cutoff=0.5)
    hint = f"did you mean {' or '.join(close)}? " if close else ""
    return (
        f"wip_pin.equations has no symbol {name!r}: {hint}map your own names onto wip_pin's with "
        f'symbols({name}="...") (the symbols are listed in docs/equations.md)'
    )
