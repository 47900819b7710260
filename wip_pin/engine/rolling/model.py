r"""A wheeled Pinocchio model with its rolling contacts: :func:`load_rolling_model` and :class:`RollingModel`.

Each wheel contributes three contact rows (:mod:`wip_pin.engine.rolling.contacts`).
Some are not constraints of this model: a row the root satisfies
identically (the WIP's axle height, fixed by its planar root) is zero, and
coaxial wheels' lateral rows are dependent on the contact manifold. Rows are
kept greedily in row order: a row is dropped when, at every sample
configuration on the contact manifold, its distance to the span of the rows
kept before it is below :data:`RANK_TOLERANCE` times the largest row norm.
The kept rows form A(q), of full row rank m, and D = ker A has dimension
nv - m.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from wip_pin.engine.rolling.contacts import (
    ROW_KINDS,
    ContactLayout,
    build_contact_layout,
    compute_contact_heights,
    compute_contact_rows,
)
from wip_pin.engine.rolling.wheels import (
    Wheel,
    WheelReport,
    check_wheels_distinct,
    detect_wheels,
    named_wheels,
    read_cylinders,
)
from wip_pin.exceptions import ChoiceError, ConstraintError, UrdfError
from wip_pin.robot.urdf_xml import read_urdf_text

#: Relative distance of a row to the span of the rows kept before it below
#: which it counts as dependent [-]: dependent rows agree to rounding
#: (~1e-15 of the row norm); independent rows of real robots differ by far
#: more than 1e-8 (a wheel's lever arm over the largest row norm).
RANK_TOLERANCE = 1e-8

#: Largest contact-height error left by :func:`project_configuration` [m].
PROJECTION_TOLERANCE = 1e-13

#: Newton iterations allowed to reach the contact manifold.
PROJECTION_ITERATIONS = 30

#: Sample configurations on the contact manifold used to select the rows.
SELECTION_SAMPLES = 5

#: Size of the random joint displacements of those samples [rad or m]:
#: large enough to leave any special configuration, small enough to stay
#: near the robot's working posture.
SELECTION_SPREAD = 0.4

ROOTS = {
    "free-flyer": pin.JointModelFreeFlyer,
    "planar": pin.JointModelPlanar,
    "fixed": None,
}

#: Standard gravity [m/s^2], the default for a URDF.
STANDARD_GRAVITY = 9.81


@dataclass(frozen=True)
class RowSelection:
    """Which contact rows A keeps, and why the others were dropped.

    Attributes:
        labels: "link kind" of every contact row, in row order (3 per wheel).
        kept: Indices of the rows kept in A, in order.
        dropped: (label, reason) of each row dropped.
    """

    labels: tuple[str, ...]
    kept: tuple[int, ...]
    dropped: tuple[tuple[str, str], ...]

    @property
    def rank(self) -> int:
        """m, the number of rows of A."""
        return len(self.kept)

    def kept_labels(self) -> list[str]:
        """Labels of the rows of A."""
        return [self.labels[i] for i in self.kept]


@dataclass
class RollingData:
    """Work space of one evaluator: the Pinocchio data of the model (never shared between threads)."""

    data: pin.Data


@dataclass(frozen=True)
class RollingModel:
    """A Pinocchio model, its wheels and the rolling rows kept.

    Attributes:
        model: Pinocchio model, root joint included (gravity along -z).
        wheels: The rolling wheels.
        ground_height: Height of the ground plane z = ground_height [m].
        gravity: g [m/s^2], along -z.
        root: "free-flyer", "planar", "fixed" or "model" (a given pin.Model's own root).
        rows: The contact rows kept in A and those dropped.
        report: What wheel detection found and rejected.
        layout: The kept rows' structure (wheel, kind, joint columns), built
            from the fields above.
        q_shape: (nq,), the shape of a configuration (read on the hot path).
        v_shape: (nv,), the shape of a velocity or a generalized force.
    """

    model: pin.Model
    wheels: tuple[Wheel, ...]
    ground_height: float
    gravity: float
    root: str
    rows: RowSelection
    report: WheelReport
    layout: ContactLayout = field(init=False, repr=False, compare=False)
    q_shape: tuple[int] = field(init=False, repr=False, compare=False)
    v_shape: tuple[int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "layout", build_contact_layout(self.model, self.wheels, self.rows.kept))
        object.__setattr__(self, "q_shape", (self.model.nq,))
        object.__setattr__(self, "v_shape", (self.model.nv,))

    @property
    def rank(self) -> int:
        """m, the number of rows of A."""
        return self.rows.rank

    @property
    def dimension_of_D(self) -> int:
        """The dimension nv - m of the distribution D = ker A."""
        return self.model.nv - self.rows.rank

    @property
    def height_rows(self) -> tuple[int, ...]:
        """Positions in A of the kept contact-height rows (the holonomic ones)."""
        return tuple(k for k, i in enumerate(self.rows.kept) if i % 3 == 0)

    def create_data(self) -> RollingData:
        """A fresh :class:`RollingData` for this model."""
        return RollingData(self.model.createData())


def _heights_and_rows(
    model: pin.Model, data: pin.Data, wheels: tuple[Wheel, ...], q: np.ndarray, ground: float, rows_used: Sequence[int]
) -> tuple[np.ndarray, np.ndarray]:
    heights = compute_contact_heights(model, data, wheels, q, ground)
    R = compute_contact_rows(model, data, wheels, q)
    return heights[[i // 3 for i in rows_used]], R[list(rows_used)]


def project_configuration(
    model: pin.Model, data: pin.Data, wheels: tuple[Wheel, ...], q: np.ndarray, ground: float, rows_used: Sequence[int]
) -> np.ndarray:
    """The configuration nearest q (minimum-norm Newton steps) with the used height rows at zero.

    Args:
        model: Pinocchio model.
        data: Its data.
        wheels: The wheels.
        q: Starting configuration (nq,).
        ground: Ground height [m].
        rows_used: Indices of height rows (multiples of 3) to satisfy.

    Raises:
        ConstraintError: When Newton's method does not reach the manifold.
    """
    q = np.array(q, dtype=float)
    if not rows_used:
        return q
    for _ in range(PROJECTION_ITERATIONS):
        heights, H = _heights_and_rows(model, data, wheels, q, ground, rows_used)
        if np.max(np.abs(heights)) <= PROJECTION_TOLERANCE:
            return q
        step = np.linalg.lstsq(H, -heights, rcond=None)[0]
        q = pin.integrate(model, q, step)
    heights, _ = _heights_and_rows(model, data, wheels, q, ground, rows_used)
    if np.max(np.abs(heights)) <= PROJECTION_TOLERANCE:
        return q
    raise ConstraintError(
        f"cannot put every wheel on the ground: contact heights {np.round(heights, 9).tolist()} m remain "
        f"after {PROJECTION_ITERATIONS} Newton steps"
    )


def starting_configuration(model: pin.Model, wheels: tuple[Wheel, ...]) -> np.ndarray:
    """The neutral configuration; a free-flyer's base turned so that the first wheel's axle is along y."""
    q = pin.neutral(model)
    if model.njoints < 2 or model.joints[1].shortname() != "JointModelFreeFlyer":
        return q
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    axle = data.oMf[wheels[0].frame_id].rotation @ wheels[0].axis_in_link
    if abs(axle[2]) < 0.5:
        return q
    target = np.array([0.0, 1.0, 0.0])
    axis = np.cross(axle, target)
    angle = math.atan2(float(np.linalg.norm(axis)), float(axle @ target))
    rotation = pin.exp3(axis / np.linalg.norm(axis) * angle)
    q[:7] = pin.SE3ToXYZQUAT(pin.SE3(rotation, np.zeros(3)))
    return q


def select_rows(
    model: pin.Model, wheels: tuple[Wheel, ...], ground: float, seed: int = 0
) -> tuple[RowSelection, np.ndarray]:
    """Rows kept in A (see the module docstring) and a configuration on the contact manifold."""
    data = model.createData()
    labels = tuple(f"{w.link} {kind}" for w in wheels for kind in ROW_KINDS)
    all_heights = tuple(range(0, 3 * len(wheels), 3))
    start = project_configuration(model, data, wheels, starting_configuration(model, wheels), ground, all_heights)
    rng = np.random.default_rng(seed)
    samples = [start]
    while len(samples) < SELECTION_SAMPLES:
        q = pin.integrate(model, start, SELECTION_SPREAD * rng.standard_normal(model.nv))
        try:
            samples.append(project_configuration(model, data, wheels, q, ground, all_heights))
        except ConstraintError:
            continue
    stacks = [compute_contact_rows(model, data, wheels, q) for q in samples]
    scale = max(float(np.max(np.linalg.norm(R, axis=1))) for R in stacks)
    if scale == 0.0:
        raise ConstraintError("every contact row is zero: no joint of the model moves a wheel")
    kept: list[int] = []
    dropped: list[tuple[str, str]] = []
    for i, label in enumerate(labels):
        distance, zero = 0.0, True
        for R in stacks:
            row = R[i]
            zero = zero and float(np.linalg.norm(row)) <= RANK_TOLERANCE * scale
            if kept:
                basis = np.linalg.qr(R[kept].T)[0]
                row = row - basis @ (basis.T @ row)
            distance = max(distance, float(np.linalg.norm(row)))
        if distance > RANK_TOLERANCE * scale:
            kept.append(i)
        elif zero:
            dropped.append((label, "zero: the root satisfies it identically"))
        else:
            coefficients = np.linalg.lstsq(stacks[0][kept].T, stacks[0][i], rcond=None)[0]
            partners = [labels[kept[k]] for k, c in enumerate(coefficients) if abs(c) > RANK_TOLERANCE]
            dropped.append((label, f"dependent on {', '.join(partners)} on the contact manifold"))
    return RowSelection(labels, tuple(kept), tuple(dropped)), start


def _build_from_urdf(text: str, root: str, source: str) -> pin.Model:
    if root not in ROOTS:
        raise ChoiceError("root", root, ROOTS)
    joint = ROOTS[root]
    try:
        return pin.buildModelFromXML(text, joint()) if joint is not None else pin.buildModelFromXML(text)
    except (RuntimeError, ValueError) as exc:
        raise UrdfError(source, f"Pinocchio cannot build a model from it ({str(exc).splitlines()[0]})") from None


def _read_source(source: object) -> tuple[str | None, pin.Model | None, str]:
    if isinstance(source, pin.Model):
        return None, source, "model"
    if isinstance(source, Path) or (isinstance(source, str) and "<robot" not in source):
        path = Path(source)
        return read_urdf_text(path), None, str(path)  # a regular file of bounded size, UTF-8
    return str(source), None, "URDF text"


def load_rolling_model(
    source: str | Path | pin.Model,
    wheels: str | list = "auto",
    root: str = "free-flyer",
    ground_height: float = 0.0,
    gravity: float | None = None,
    geometry: str | None = None,
) -> RollingModel:
    """Build the rolling model of a wheeled robot.

    Args:
        source: URDF text, a path to a URDF, or a ``pin.Model`` (root included;
            its wheels must then be named, with their radius).
        wheels: "auto" (URDF only), or a list of joint or link names (radius
            from the cylinder), or of (name, radius [m]) pairs.
        root: Root joint added to a URDF: "free-flyer", "planar" or "fixed".
        ground_height: Height of the ground plane [m].
        gravity: g [m/s^2] along -z (default: 9.81 for a URDF, a model's own).
        geometry: URDF text giving a ``pin.Model``'s cylinders (for instance
            the URDF of a model reduced by ``pin.buildReducedModel``).

    Raises:
        UrdfError: No wheel, a wheel with no radius, a wheel axis not along its cylinder.
        ConstraintError: The rows leave the robot no motion, or the wheels cannot all touch the ground.
        ChoiceError: An unknown root.
    """
    text, given, name = _read_source(source)
    if not (isinstance(ground_height, int | float) and math.isfinite(ground_height)):
        raise ConstraintError(f"ground height {ground_height!r}: expected a finite number [m]")
    if given is not None:
        text = geometry
        model = pin.Model(given)
        root_name = "model"
        g = -float(model.gravity.linear[2]) if gravity is None else float(gravity)
    else:
        assert text is not None
        read_cylinders(text, name)  # the wheels' geometry is checked before urdfdom reads the file
        model = _build_from_urdf(text, root, name)
        root_name = root
        g = STANDARD_GRAVITY if gravity is None else float(gravity)
    if not (math.isfinite(g) and g > 0.0):
        raise ConstraintError(f"gravity {g!r}: expected a positive number [m/s^2] along -z")
    model.gravity = pin.Motion(np.array([0.0, 0.0, -g]), np.zeros(3))
    if isinstance(wheels, str):
        if wheels != "auto":
            raise ChoiceError("wheels", wheels, ["auto", "a list of joint names"])
        if text is None:
            raise UrdfError(name, "a pin.Model has no geometry: name its wheels with their radius")
        report = detect_wheels(model, text, name)
    else:
        report = named_wheels(model, list(wheels), text, name)
    check_wheels_distinct(report.wheels)
    rows, _ = select_rows(model, report.wheels, float(ground_height))
    if rows.rank >= model.nv:
        raise ConstraintError(
            f"{name}: the {rows.rank} independent rolling rows leave no motion to a model with nv {model.nv} "
            f"(root '{root_name}'): the robot has fewer degrees of freedom than its wheels constrain"
        )
    return RollingModel(model, report.wheels, float(ground_height), g, root_name, rows, report)


__all__ = [
    "PROJECTION_TOLERANCE",
    "RANK_TOLERANCE",
    "ROOTS",
    "RollingData",
    "RollingModel",
    "RowSelection",
    "load_rolling_model",
    "project_configuration",
    "select_rows",
    "starting_configuration",
]
