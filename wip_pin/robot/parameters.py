"""Physical parameters of the wheeled inverted pendulum, in SI units.

The symbols are those of Gajbhiye, Banavar & Delgado, "Symmetries in the
wheeled inverted pendulum mechanism" (section 2, "System description").
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

from wip_pin.atomic import write_text_atomic
from wip_pin.exceptions import ParameterError, ParameterFileError
from wip_pin.input_files import PARAMETER_SIZE_LIMIT, read_regular_file

#: Relative slack allowed in the triangle inequality of principal inertias
#: [-]. A flat plate sits exactly on the bound (I_zz = I_xx + I_yy); values
#: written with a handful of decimals may overshoot it by rounding.
TRIANGLE_INEQUALITY_SLACK = 1e-9


#: Significant digits kept of a computed inertia: the sum of products of decimal sizes carries binary
#: rounding noise (1.5 (0.1² + 0.16²) / 12 = 0.004450000000000001) that would show in every TOML and
#: URDF file; 15 digits is the most that every double round-trips through, and the change is < 1e-15.
INERTIA_DIGITS = 15


def decimal_value(x: float) -> float:
    """``x`` as the nearest number of :data:`INERTIA_DIGITS` significant decimal digits (0.00445, not ...001)."""
    return float(f"{x:.{INERTIA_DIGITS}g}")


def box_inertia(mass: float, size_x: float, size_y: float, size_z: float) -> tuple[float, float, float]:
    """Principal inertia of a uniform solid box at its centre [kg m^2].

    Args:
        mass: Box mass [kg].
        size_x: Edge length along x [m].
        size_y: Edge length along y [m].
        size_z: Edge length along z [m].

    Returns:
        (I_xx, I_yy, I_zz) [kg m^2].
    """
    k = mass / 12.0
    return (
        decimal_value(k * (size_y**2 + size_z**2)),
        decimal_value(k * (size_x**2 + size_z**2)),
        decimal_value(k * (size_x**2 + size_y**2)),
    )


def disc_inertia(mass: float, radius: float, width: float) -> tuple[float, float]:
    """Inertia of a uniform solid cylinder about its axis and a diameter [kg m^2].

    Args:
        mass: Cylinder mass [kg].
        radius: Cylinder radius [m].
        width: Cylinder length along its axis [m].

    Returns:
        (axial, diametral) inertia at the centre [kg m^2].
    """
    return (decimal_value(0.5 * mass * radius**2), decimal_value(mass * (3.0 * radius**2 + width**2) / 12.0))


@dataclass(frozen=True)
class WipParameters:
    """Physical parameters of a symmetric WIP (SI units).

    The body frame has its origin at the axle midpoint, x forward, y to the
    left along the axle, z up along the body when upright. Paper symbols in
    brackets.

    Attributes:
        body_mass: Body mass [kg] (m_b).
        com_distance: Distance from the axle to the body centre of mass, along
            the body z axis [m] (b).
        body_inertia: Principal inertia of the body at its centre of mass about
            the body x, y, z axes [kg m^2] ((I_Bxx, I_Byy, I_Bzz); the paper
            also writes I_Bz for I_Bzz and I_B for I_Byy).
        wheel_mass: Mass of each wheel [kg] (m_W).
        wheel_radius: Rolling radius of each wheel [m] (r).
        wheel_inertia_axial: Inertia of each wheel about its axle [kg m^2]
            (I_Wyy).
        wheel_inertia_diametral: Inertia of each wheel about a diameter
            [kg m^2] (I_Wzz = I_Wxx).
        track_width: Distance between the two wheel-ground contact points [m]
            (d, read as the full track; the paper is ambiguous, see the errata
            report).
        gravity: Gravitational acceleration, pointing down [m/s^2] (g).
    """

    body_mass: float
    com_distance: float
    body_inertia: tuple[float, float, float]
    wheel_mass: float
    wheel_radius: float
    wheel_inertia_axial: float
    wheel_inertia_diametral: float
    track_width: float
    gravity: float = 9.81

    def __post_init__(self) -> None:
        check_parameter_values(self._raw_values())

    def _raw_values(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def default(cls) -> WipParameters:
        """The default robot: a desktop-scale WIP.

        The numbers are not measured on a real robot: they are the inertias
        of uniform solids of plausible size for a hobby self-balancing robot
        (a few kilograms, a 30 cm body on 10 cm wheels), computed with
        :func:`box_inertia` and :func:`disc_inertia`:

        * body: a 1.5 kg box, 0.10 m deep (x), 0.16 m wide (y), 0.30 m tall
          (z), its bottom 5 cm above the axle, so its centre of mass is
          b = 0.20 m above the axle;
        * wheels: solid discs of 0.2 kg, radius 0.05 m, width 0.02 m;
        * track: the wheel contact points 0.20 m apart (1 cm of clearance
          between the body and each wheel).
        """
        body_mass = 1.5  # [kg]
        wheel_mass = 0.2  # [kg]
        wheel_radius = 0.05  # [m]
        axial, diametral = disc_inertia(wheel_mass, wheel_radius, 0.02)
        return cls(
            body_mass=body_mass,
            com_distance=0.20,
            body_inertia=box_inertia(body_mass, 0.10, 0.16, 0.30),
            wheel_mass=wheel_mass,
            wheel_radius=wheel_radius,
            wheel_inertia_axial=axial,
            wheel_inertia_diametral=diametral,
            track_width=0.20,
        )

    @classmethod
    def from_dict(cls, values: dict[str, Any], source: str | None = None) -> WipParameters:
        """Build from a mapping with the field names as keys.

        ``gravity`` is optional (default 9.81 m/s^2); every other field is
        required, and unknown keys are refused.

        Raises:
            ParameterError: On a missing, unknown, ill-typed or out-of-range
                field.
        """
        names = [f.name for f in fields(cls)]
        for key in values:
            if key not in names:
                raise ParameterError(key, values[key], f"one of the fields {', '.join(names)}", source)
        for name in names:
            if name not in values and name != "gravity":
                raise ParameterError(name, None, "a value (the field is missing)", source)
        checked = check_parameter_values(values, source)
        return cls(**checked)

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (``body_inertia`` as a list)."""
        out = asdict(self)
        out["body_inertia"] = list(self.body_inertia)
        return out

    def to_toml(self) -> str:
        """The parameters as TOML text, one key per field, units in comments."""
        lines = ["# wip_pin robot parameters, SI units (see wip_pin.WipParameters)"]
        for name, value in self.to_dict().items():
            unit = _UNITS[name]
            if isinstance(value, list):
                text = "[" + ", ".join(repr(float(x)) for x in value) + "]"
            else:
                text = repr(float(value))
            lines.append(f"{name} = {text}  # {unit}")
        return "\n".join(lines) + "\n"

    def with_values(self, **changes: Any) -> WipParameters:
        """A copy with some fields changed (validated like the constructor)."""
        values = self._raw_values()
        for key in changes:
            if key not in values:
                raise ParameterError(key, changes[key], f"one of the fields {', '.join(values)}")
        values.update(changes)
        return WipParameters(**values)

    @property
    def total_mass(self) -> float:
        """Body plus both wheels [kg]."""
        return self.body_mass + 2.0 * self.wheel_mass

    @property
    def body_box_size(self) -> tuple[float, float, float]:
        """Edges (x, y, z) of the uniform box with the body's mass and inertia [m].

        Used for the body's visual and collision geometry and for the
        body-ground contact test. The triangle inequality makes every edge
        real.
        """
        ixx, iyy, izz = self.body_inertia
        k = 6.0 / self.body_mass
        return (
            math.sqrt(max(k * (iyy + izz - ixx), 0.0)),
            math.sqrt(max(k * (ixx + izz - iyy), 0.0)),
            math.sqrt(max(k * (ixx + iyy - izz), 0.0)),
        )

    @property
    def wheel_width(self) -> float:
        """Width of the uniform disc with the wheel's inertias [m] (visual only).

        The disc of radius ``sqrt(2 I_Wyy / m_W)`` and this width has both of
        the wheel's inertias; a thin ring gives zero, clamped to a tenth of
        the radius so that the wheel stays visible.
        """
        width_sq = (12.0 * self.wheel_inertia_diametral - 6.0 * self.wheel_inertia_axial) / self.wheel_mass
        return max(math.sqrt(max(width_sq, 0.0)), 0.1 * self.wheel_radius)


_UNITS = {
    "body_mass": "[kg] m_b",
    "com_distance": "[m] b, axle to body centre of mass",
    "body_inertia": "[kg m^2] (I_Bxx, I_Byy, I_Bzz) principal, at the body COM",
    "wheel_mass": "[kg] m_W, each wheel",
    "wheel_radius": "[m] r",
    "wheel_inertia_axial": "[kg m^2] I_Wyy, each wheel about its axle",
    "wheel_inertia_diametral": "[kg m^2] I_Wzz = I_Wxx, each wheel about a diameter",
    "track_width": "[m] d, distance between the wheel contact points",
    "gravity": "[m/s^2] g, downwards",
}


#: Largest mass, length, inertia or gravity accepted, in SI units [kg, m,
#: kg m^2, m/s^2]: no robot comes near it, and the dynamics multiply such
#: numbers together (a 1e308 inertia overflowed into a LinAlgError).
MAGNITUDE_LIMIT = 1e12


def _check_positive_number(name: str, value: Any, source: str | None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, value, f"a number ({_UNITS[name]})", source)
    try:
        value = float(value)
    except OverflowError:  # an integer beyond double precision (TOML integers are unbounded)
        raise ParameterError(name, value, "a finite number (this integer overflows double precision)", source) from None
    if not math.isfinite(value):
        raise ParameterError(name, value, "a finite number", source)
    if value <= 0.0:
        raise ParameterError(name, value, f"a number > 0 ({_UNITS[name]})", source)
    if value > MAGNITUDE_LIMIT:
        raise ParameterError(name, value, f"a number <= {MAGNITUDE_LIMIT:g} ({_UNITS[name]})", source)
    return value


def check_triangle_inequality(name: str, principal: tuple[float, float, float], source: str | None = None) -> None:
    """Raise unless each principal moment is at most the sum of the other two.

    Args:
        name: Field name used in the error message.
        principal: Three principal moments of inertia [kg m^2].
        source: Optional file the values came from.

    Raises:
        ParameterError: When a moment exceeds the sum of the other two (no
            rigid body has such an inertia).
    """
    total = sum(principal)
    for i, moment in enumerate(principal):
        others = total - moment
        if moment > others * (1.0 + TRIANGLE_INEQUALITY_SLACK):
            raise ParameterError(
                name,
                tuple(principal),
                f"principal moments with each at most the sum of the other two "
                f"(component {i} = {moment:g} > {others:g})",
                source,
            )


def check_parameter_values(values: dict[str, Any], source: str | None = None) -> dict[str, Any]:
    """Validate raw parameter values and return them as floats.

    Raises:
        ParameterError: Naming the first invalid field and what is valid.
    """
    out: dict[str, Any] = {}
    for name, value in values.items():
        if name == "body_inertia":
            if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 3:
                raise ParameterError(name, value, "three numbers (I_Bxx, I_Byy, I_Bzz) [kg m^2]", source)
            out[name] = tuple(_check_positive_number(name, x, source) for x in value)
        else:
            out[name] = _check_positive_number(name, value, source)
    if "body_inertia" in out:
        check_triangle_inequality("body_inertia", out["body_inertia"], source)
    if "wheel_inertia_axial" in out and "wheel_inertia_diametral" in out:
        axial, diametral = out["wheel_inertia_axial"], out["wheel_inertia_diametral"]
        if axial > 2.0 * diametral * (1.0 + TRIANGLE_INEQUALITY_SLACK):
            raise ParameterError(
                "wheel_inertia_axial",
                axial,
                f"at most twice wheel_inertia_diametral = {2.0 * diametral:g} (triangle inequality of "
                "the wheel's principal inertias)",
                source,
            )
    return out


def load_parameters(path: str | Path) -> WipParameters:
    """Read parameters from a TOML file written by :meth:`WipParameters.to_toml`.

    Raises:
        ParameterFileError: When the file is missing, unreadable or not TOML.
        ParameterError: When a field is missing, unknown or invalid.
    """
    return WipParameters.from_dict(read_parameter_toml(path), source=str(path))


def read_parameter_toml(path: str | Path) -> dict[str, Any]:
    """The table of a TOML parameter file: a regular file of at most :data:`PARAMETER_SIZE_LIMIT` bytes, UTF-8.

    Raises:
        ParameterFileError: When the file is missing, not a regular file, too large, not UTF-8, not TOML,
            nested too deeply, or holds an integer too long to convert.
    """
    path = Path(path)
    data = read_regular_file(
        path, PARAMETER_SIZE_LIMIT, "a TOML parameter file", ParameterFileError, "no such parameter file"
    )
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterFileError(str(path), f"cannot read as UTF-8 text: {exc}") from None
    try:
        values = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterFileError(str(path), f"not valid TOML ({exc})") from None
    except RecursionError:  # arrays or tables nested thousands deep
        raise ParameterFileError(str(path), "not valid TOML for parameters (nested too deeply)") from None
    except ValueError as exc:  # an integer of more digits than Python converts
        raise ParameterFileError(str(path), f"not valid TOML for parameters ({exc})") from None
    return values


def save_parameters(params: WipParameters, path: str | Path) -> None:
    """Write parameters as TOML, atomically (the old file survives a failure)."""
    write_text_atomic(path, params.to_toml())
