"""Parameters of the Whipple bicycle, with the names and units of Meijaard et al. 2007.

Meijaard, Papadopoulos, Ruina & Schwab 2007, "Linearized dynamics equations
for the balance and steer of a bicycle: a benchmark and review", Proc. R.
Soc. A 463:1955-1982, section 2 and Table 1. The benchmark's reference frame
has its origin at the rear contact point, x forward, y to the right, z down,
in the upright reference configuration; every position and inertia below is
expressed in it. Four bodies: the rear wheel R, the rear frame with the rider
B, the front frame (fork and handlebar) H, the front wheel F.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from wip_pin.atomic import write_text_atomic
from wip_pin.exceptions import ParameterError
from wip_pin.robot.parameters import read_parameter_toml

#: Relative slack allowed in the triangle inequality of principal inertias
#: [-]: a thin disc sits exactly on the bound (I_yy = 2 I_xx), and values
#: written with a handful of decimals may overshoot it by rounding.
TRIANGLE_INEQUALITY_SLACK = 1e-9

#: Units and meaning of each field, in the order of Meijaard's Table 1.
UNITS: dict[str, str] = {
    "w": "[m] wheel base",
    "c": "[m] trail (front contact behind the steer axis' ground point when > 0)",
    "lam": "[rad] steer axis tilt lambda, from the vertical, |lam| < pi/2",
    "g": "[m/s^2] gravity",
    "r_R": "[m] rear wheel radius",
    "m_R": "[kg] rear wheel mass",
    "I_Rxx": "[kg m^2] rear wheel inertia about a diameter (I_Rzz = I_Rxx)",
    "I_Ryy": "[kg m^2] rear wheel inertia about its axle",
    "x_B": "[m] rear frame + rider centre of mass, forward of the rear contact",
    "z_B": "[m] rear frame + rider centre of mass, z down (negative above the ground)",
    "m_B": "[kg] rear frame + rider mass",
    "I_Bxx": "[kg m^2] rear frame + rider inertia at its centre of mass",
    "I_Byy": "[kg m^2] rear frame + rider inertia at its centre of mass",
    "I_Bzz": "[kg m^2] rear frame + rider inertia at its centre of mass",
    "I_Bxz": "[kg m^2] rear frame + rider product of inertia (benchmark sign convention)",
    "x_H": "[m] front frame centre of mass, forward of the rear contact",
    "z_H": "[m] front frame centre of mass, z down",
    "m_H": "[kg] front frame (fork + handlebar) mass",
    "I_Hxx": "[kg m^2] front frame inertia at its centre of mass",
    "I_Hyy": "[kg m^2] front frame inertia at its centre of mass",
    "I_Hzz": "[kg m^2] front frame inertia at its centre of mass",
    "I_Hxz": "[kg m^2] front frame product of inertia (benchmark sign convention)",
    "r_F": "[m] front wheel radius",
    "m_F": "[kg] front wheel mass",
    "I_Fxx": "[kg m^2] front wheel inertia about a diameter (I_Fzz = I_Fxx)",
    "I_Fyy": "[kg m^2] front wheel inertia about its axle",
}

_POSITIVE = ("w", "g", "r_R", "m_R", "I_Rxx", "I_Ryy", "m_B", "I_Byy", "m_H", "I_Hyy", "r_F", "m_F", "I_Fxx", "I_Fyy")


@dataclass(frozen=True)
class WhippleParameters:
    """The 25 parameters of the benchmark bicycle (Meijaard et al. 2007, Table 1), SI units.

    Field names are the benchmark's symbols (``lam`` is lambda). Positions are
    in the benchmark frame (origin at the rear contact, x forward, y right,
    z down); the inertia tensors of B and H are at their centres of mass in
    that frame, ``I_Bxz`` being the xz entry of the tensor
    [[I_xx, 0, I_xz], [0, I_yy, 0], [I_xz, 0, I_zz]] as the benchmark prints
    it. See :data:`UNITS` for the meaning and unit of each field.
    """

    w: float
    c: float
    lam: float
    g: float
    r_R: float
    m_R: float
    I_Rxx: float
    I_Ryy: float
    x_B: float
    z_B: float
    m_B: float
    I_Bxx: float
    I_Byy: float
    I_Bzz: float
    I_Bxz: float
    x_H: float
    z_H: float
    m_H: float
    I_Hxx: float
    I_Hyy: float
    I_Hzz: float
    I_Hxz: float
    r_F: float
    m_F: float
    I_Fxx: float
    I_Fyy: float

    def __post_init__(self) -> None:
        checked = check_whipple_values(self.to_dict())
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    @classmethod
    def benchmark(cls) -> WhippleParameters:
        """The benchmark bicycle of Meijaard et al. 2007, Table 1 (lambda = pi/10)."""
        return cls(
            w=1.02,
            c=0.08,
            lam=math.pi / 10.0,
            g=9.81,
            r_R=0.3,
            m_R=2.0,
            I_Rxx=0.0603,
            I_Ryy=0.12,
            x_B=0.3,
            z_B=-0.9,
            m_B=85.0,
            I_Bxx=9.2,
            I_Byy=11.0,
            I_Bzz=2.8,
            I_Bxz=2.4,
            x_H=0.9,
            z_H=-0.7,
            m_H=4.0,
            I_Hxx=0.05892,
            I_Hyy=0.06,
            I_Hzz=0.00708,
            I_Hxz=-0.00756,
            r_F=0.35,
            m_F=3.0,
            I_Fxx=0.1405,
            I_Fyy=0.28,
        )

    @classmethod
    def from_dict(cls, values: dict[str, Any], source: str | None = None) -> WhippleParameters:
        """Build from a mapping with the field names as keys; every field is required.

        Raises:
            ParameterError: On a missing, unknown, ill-typed or out-of-range field.
        """
        names = [f.name for f in fields(cls)]
        for key in values:
            if key not in names:
                raise ParameterError(key, values[key], f"one of the fields {', '.join(names)}", source)
        for name in names:
            if name not in values:
                raise ParameterError(name, None, f"a value {UNITS[name]} (the field is missing)", source)
        return cls(**check_whipple_values(values, source))

    def to_dict(self) -> dict[str, float]:
        """The fields as a plain dict, in Table 1's order."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def to_toml(self) -> str:
        """The parameters as TOML text, one key per field, units in comments."""
        lines = ["# Whipple bicycle parameters (Meijaard et al. 2007, Table 1 names), SI units"]
        lines += [f"{name} = {float(value)!r}  # {UNITS[name]}" for name, value in self.to_dict().items()]
        return "\n".join(lines) + "\n"

    def with_values(self, **changes: Any) -> WhippleParameters:
        """A copy with some fields changed (validated like the constructor)."""
        values = self.to_dict()
        for key in changes:
            if key not in values:
                raise ParameterError(key, changes[key], f"one of the fields {', '.join(values)}")
        values.update(changes)
        return WhippleParameters(**values)

    @property
    def total_mass(self) -> float:
        """m_T = m_R + m_B + m_H + m_F [kg]."""
        return self.m_R + self.m_B + self.m_H + self.m_F

    def inertia_tensor(self, body: str) -> np.ndarray:
        """Inertia tensor of body ``"R"``, ``"B"``, ``"H"`` or ``"F"`` at its centre of mass, benchmark frame.

        Returns:
            (3, 3) symmetric tensor [kg m^2]; the wheels' I_zz equals their I_xx.
        """
        if body in ("R", "F"):
            ixx, iyy = getattr(self, f"I_{body}xx"), getattr(self, f"I_{body}yy")
            return np.diag([ixx, iyy, ixx])
        if body in ("B", "H"):
            ixx, iyy, izz, ixz = (getattr(self, f"I_{body}{k}") for k in ("xx", "yy", "zz", "xz"))
            return np.array([[ixx, 0.0, ixz], [0.0, iyy, 0.0], [ixz, 0.0, izz]])
        raise ParameterError("body", body, "one of R, B, H, F")

    def moore_geometry(self) -> tuple[float, float, float]:
        """Moore's offsets (d1, d2, d3) [m] from w, c, lambda, r_R and r_F.

        d1: rear wheel centre to the steer axis (perpendicular); d3: front
        wheel centre to the steer axis; d2: distance along the steer axis
        between the feet of those two perpendiculars (Moore 2012, Fig. 2.2).
        """
        cos_lam, sin_lam = math.cos(self.lam), math.sin(self.lam)
        d1 = (self.w + self.c) * cos_lam - self.r_R * sin_lam
        d3 = self.r_F * sin_lam - self.c * cos_lam
        d2 = self.w * sin_lam + (self.r_R - self.r_F) * cos_lam
        return d1, d2, d3


def _check_finite(name: str, value: Any, source: str | None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, value, f"a number {UNITS[name]}", source)
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(name, value, f"a finite number {UNITS[name]}", source)
    return value


def _check_body_inertia(body: str, values: dict[str, float], source: str | None) -> None:
    ixx, iyy, izz, ixz = (values[f"I_{body}{k}"] for k in ("xx", "yy", "zz", "xz"))
    tensor = np.array([[ixx, 0.0, ixz], [0.0, iyy, 0.0], [ixz, 0.0, izz]])
    principal = np.linalg.eigvalsh(tensor)
    if principal[0] <= 0.0:
        raise ParameterError(
            f"I_{body}xz",
            ixz,
            f"an inertia tensor that is positive definite (I_{body}xx I_{body}zz > I_{body}xz^2, "
            f"I_{body}xx > 0, I_{body}zz > 0; principal moments {principal[0]:g}, {principal[1]:g}, {principal[2]:g})",
            source,
        )
    check_principal_triangle(f"I_{body}", principal, source)


def check_principal_triangle(name: str, principal: Any, source: str | None = None) -> None:
    """Raise unless each principal moment is at most the sum of the other two (a rigid body's inertia).

    Args:
        name: Field name used in the error message.
        principal: Three principal moments [kg m^2].
        source: Optional file the values came from.

    Raises:
        ParameterError: When a moment exceeds the sum of the other two.
    """
    total = float(sum(principal))
    for moment in principal:
        others = total - float(moment)
        if float(moment) > others * (1.0 + TRIANGLE_INEQUALITY_SLACK):
            raise ParameterError(
                name,
                tuple(float(p) for p in principal),
                f"principal moments each at most the sum of the other two ({float(moment):g} > {others:g})",
                source,
            )


def check_whipple_values(values: dict[str, Any], source: str | None = None) -> dict[str, float]:
    """Validate raw Whipple parameter values and return them as floats.

    Raises:
        ParameterError: Naming the first invalid field and what would be valid.
    """
    out = {name: _check_finite(name, value, source) for name, value in values.items()}
    for name in _POSITIVE:
        if out[name] <= 0.0:
            raise ParameterError(name, out[name], f"a number > 0 {UNITS[name]}", source)
    if not abs(out["lam"]) < math.pi / 2.0:
        raise ParameterError("lam", out["lam"], f"an angle with |lam| < pi/2 {UNITS['lam']}", source)
    for wheel in ("R", "F"):
        axial, diametral = out[f"I_{wheel}yy"], out[f"I_{wheel}xx"]
        if axial > 2.0 * diametral * (1.0 + TRIANGLE_INEQUALITY_SLACK):
            raise ParameterError(
                f"I_{wheel}yy",
                axial,
                f"at most 2 I_{wheel}xx = {2.0 * diametral:g} (triangle inequality of the wheel's inertia)",
                source,
            )
    for body in ("B", "H"):
        _check_body_inertia(body, out, source)
    return out


def load_whipple_parameters(path: str | Path) -> WhippleParameters:
    """Read Whipple parameters from a TOML file written by :meth:`WhippleParameters.to_toml`.

    Raises:
        ParameterFileError: When the file is missing, unreadable or not TOML.
        ParameterError: When a field is missing, unknown or invalid.
    """
    return WhippleParameters.from_dict(read_parameter_toml(path), source=str(path))


def save_whipple_parameters(params: WhippleParameters, path: str | Path) -> None:
    """Write parameters as TOML, atomically (the old file survives a failure)."""
    write_text_atomic(path, params.to_toml())
