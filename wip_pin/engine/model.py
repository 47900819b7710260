"""The 6-DoF Pinocchio model of the WIP: :func:`load_wip` and :class:`WipModel`.

The URDF's root link (the body) is attached to the world through two joints:
a ``planar`` joint ``root_planar`` (x, y, theta of the axle midpoint on the
ground) and a revolute joint ``root_pitch`` about y, placed at axle height r
(the pitch alpha). With the two wheel joints this gives nv = 6. See
:mod:`wip_pin.engine.coordinates` for the layout of q and v.

Why two joints and not one ``JointModelComposite``: with a composite root,
pin 4.1's ``computeCoriolisMatrix`` returns a wrong C (C v differs from
``nonLinearEffects`` minus gravity by ~1e-2 at ordinary states) while CRBA,
RNEA and ABA agree; with two plain joints every algorithm agrees (see
``tests/test_model.py``).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from lxml import etree

from wip_pin.engine.coordinates import CoordinateLayout, build_configuration
from wip_pin.exceptions import NotExpressibleError, ParameterError, StateError, UrdfError
from wip_pin.robot.parameters import WipParameters
from wip_pin.robot.urdf_reader import (
    GEOMETRY_TOLERANCE,
    WipStructure,
    inspect_urdf,
    parameters_from_structure,
)
from wip_pin.robot.urdf_writer import build_urdf
from wip_pin.robot.urdf_xml import parse_urdf_xml, read_urdf_text

if TYPE_CHECKING:
    from wip_pin.engine.dynamics import ReducedDynamics

#: Names of the root joints in the Pinocchio model.
PLANAR_JOINT = "root_planar"
PITCH_JOINT = "root_pitch"
#: Frame on the pitch axis at the axle midpoint (moves with the body's pitch).
AXLE_FRAME = "wip_pin_axle_midpoint"
#: Name of the link added when the URDF's body frame is not at the axle.
AXLE_LINK = "wip_pin_axle"

#: Largest condition number of the mass matrix M (upright, at rest) of a
#: robot this tool accepts [-]. Accelerations lose about log10(cond) of the
#: 16 digits of double precision: beyond 1e12 fewer than 4 remain, which is
#: a degenerate robot (a massless wheel, a typo of many orders of magnitude)
#: rather than a real one (the test robots are near 1e4).
MASS_MATRIX_CONDITION_LIMIT = 1e12


def _axle_at_origin(urdf_text: str, structure: WipStructure) -> str:
    """URDF text whose root frame is at the axle midpoint (body axes kept).

    The text is re-read by the reader's one strict parser (the same parser
    on the same, already accepted bytes), so Pinocchio is given exactly the
    document the reader inspected, with one link and one fixed joint added.
    """
    if np.linalg.norm(structure.axle_midpoint) <= GEOMETRY_TOLERANCE:
        return urdf_text
    root = parse_urdf_xml("<URDF text>", urdf_text.encode("utf-8"))
    offset = -structure.axle_midpoint
    link = etree.Element("link", {"name": AXLE_LINK})
    joint = etree.Element("joint", {"name": f"{AXLE_LINK}_to_{structure.body_link}", "type": "fixed"})
    etree.SubElement(joint, "parent", {"link": AXLE_LINK})
    etree.SubElement(joint, "child", {"link": structure.body_link})
    etree.SubElement(joint, "origin", {"xyz": " ".join(repr(float(x)) for x in offset), "rpy": "0 0 0"})
    root.insert(0, joint)
    root.insert(0, link)
    return etree.tostring(root, encoding="unicode")


#: Relative slack when comparing the total mass Pinocchio built with the
#: reader's [-]: both sum the same decimal masses in double precision, so
#: they agree to rounding (1e-15); a link one reader dropped differs by far more.
MODEL_AGREEMENT_TOLERANCE = 1e-9


def check_models_agree(model: pin.Model, structure: WipStructure, source: str) -> None:
    """Raise :class:`UrdfError` unless Pinocchio's model is the robot the reader read.

    Compared: the wheel joint names, the fixed joint and link names (as
    Pinocchio's frames) and the total mass. A URDF the two parsers read
    differently (a part dropped, a name decoded otherwise) fails here instead
    of giving a silently different robot.
    """
    built = [model.names[j] for j in range(1, model.njoints) if model.names[j] not in (PLANAR_JOINT, PITCH_JOINT)]
    wheels = [structure.left.joint, structure.right.joint]
    if sorted(built) != sorted(wheels):
        raise UrdfError(
            source, f"Pinocchio read the joints {built} where the URDF reader found the wheel joints {wheels}"
        )
    frames = {f.name for f in model.frames if f.type == pin.FrameType.BODY}
    links = set(structure.link_names) | ({AXLE_LINK} if AXLE_LINK in frames else set())
    if frames != links:
        differ = sorted(frames ^ links)
        raise UrdfError(
            source,
            f"Pinocchio built {len(frames)} links where the URDF reader read {len(structure.link_names)} "
            f"(differing: {', '.join(differ[:5])}): the two parsers disagree on this file",
        )
    fixed = {f.name for f in model.frames if f.type == pin.FrameType.FIXED_JOINT and f.name != "universe"}
    expected_fixed = set(structure.fixed_joint_names) | {n for n in fixed if n.startswith(AXLE_LINK)}
    if fixed != expected_fixed:
        raise UrdfError(
            source,
            f"Pinocchio read the fixed joints {sorted(fixed)} where the URDF reader read "
            f"{sorted(structure.fixed_joint_names)}: the two parsers disagree on this file",
        )
    mass = float(sum(inertia.mass for inertia in model.inertias))
    if not abs(mass - structure.total_mass) <= MODEL_AGREEMENT_TOLERANCE * max(abs(structure.total_mass), 1e-300):
        raise UrdfError(
            source,
            f"Pinocchio's model has a total mass of {mass!r} kg where the URDF reader read "
            f"{structure.total_mass!r} kg: the two parsers disagree on this file",
        )


def build_root_model(wheel_radius: float) -> tuple[pin.Model, int]:
    """Planar joint on the ground, then the pitch joint about y at axle height [m].

    Returns:
        The two-joint model and the id of the frame the body attaches to.
    """
    root = pin.Model()
    planar = root.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), PLANAR_JOINT)
    pitch = root.addJoint(
        planar, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([0.0, 0.0, wheel_radius])), PITCH_JOINT
    )
    frame = root.addFrame(pin.Frame(AXLE_FRAME, pitch, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    return root, frame


def build_pinocchio_model(urdf: str, wheel_radius: float) -> pin.Model:
    """The 6-DoF model: the URDF (fixed-base parse) appended to the root joints."""
    root, frame = build_root_model(wheel_radius)
    body = pin.buildModelFromXML(urdf)
    return pin.appendModel(root, body, frame, pin.SE3.Identity())


@contextlib.contextmanager
def _native_stderr_captured() -> Iterator[list[str]]:
    """Collect what native code writes to file descriptor 2 (urdfdom's parser messages).

    Yields a list that holds the captured text once the block has ended.
    """
    captured: list[str] = []
    sys.stderr.flush()
    try:
        saved = os.dup(2)
    except OSError:  # no file descriptor 2: nothing to capture
        yield captured
        return
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield captured
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            captured.append(sink.read().decode("utf-8", "replace"))


def _urdfdom_errors(text: str) -> list[str]:
    """The ``Error:`` messages of urdfdom's output, one string each (without their source line)."""
    return [line.split("Error:", 1)[1].strip() for line in text.splitlines() if line.lstrip().startswith("Error:")]


def _load_pinocchio_model(urdf: str, wheel_radius: float, source: str) -> pin.Model:
    """:func:`build_pinocchio_model`, with urdfdom's messages turned into one :class:`UrdfError`.

    urdfdom (Pinocchio's URDF parser) prints its errors on the process's
    standard error, several lines each, and for some (an unparsable
    ``<inertial>``) still returns a model, without that element. Both are
    refused here: the message names what urdfdom found.
    """
    failure: Exception | None = None
    with _native_stderr_captured() as captured:
        try:
            model = build_pinocchio_model(urdf, wheel_radius)
        except Exception as exc:  # Pinocchio's URDF parser raises RuntimeError/ValueError
            failure = exc
    native = captured[0] if captured else ""
    errors = _urdfdom_errors(native)
    if failure is not None or errors:
        detail = "; ".join(errors) or str(failure)
        raise UrdfError(source, f"Pinocchio cannot load this URDF ({detail})")
    if native.strip():
        sys.stderr.write(native)  # warnings of a successful parse are passed on
    return model


def _check_mass_matrix(model: pin.Model, data: pin.Data, source: str) -> None:
    """Raise :class:`UrdfError` unless M at the neutral configuration is finite and well-conditioned."""
    with np.errstate(all="ignore"):
        M = pin.crba(model, data, pin.neutral(model))
        M = np.triu(M) + np.triu(M, 1).T
        if not np.all(np.isfinite(M)):
            raise UrdfError(
                source,
                "the mass matrix is not finite: masses or inertias overflow double precision (check their units)",
            )
        moments = np.linalg.eigvalsh(M)
    if not moments[0] > moments[-1] / MASS_MATRIX_CONDITION_LIMIT:
        names = [model.names[j] for j in range(1, model.njoints)]
        raise UrdfError(
            source,
            f"the mass matrix is singular or ill-conditioned (eigenvalues from {moments[0]:.3g} to "
            f"{moments[-1]:.3g}, more than {MASS_MATRIX_CONDITION_LIMIT:g} apart): every joint ({', '.join(names)}) "
            "must move some mass or inertia (a wheel needs an inertia about its axle), and masses and inertias "
            "must not span so many orders of magnitude (check their units)",
        )


@dataclass(frozen=True)
class WheelFrames:
    """Pinocchio ids of the two wheel joint frames (left = paper's wheel 1)."""

    left: int
    right: int


class WipModel:
    """The Pinocchio model and data of a WIP, with its geometry.

    Attributes:
        model: Pinocchio model (nq 9 for continuous wheels, nv 6).
        data: Pinocchio data, reused by every computation on this model.
        urdf: The URDF text that was loaded (with an axle link added when the
            body frame is not at the axle).
        source: Where the URDF came from (path, ``<URDF text>`` or
            ``<WipParameters>``), for messages.
        structure: Body and wheels as found in the URDF.
        params: The robot's :class:`WipParameters`, or None when the URDF is
            a robot they cannot express (see :attr:`params_unavailable_reason`).
        params_unavailable_reason: Why ``params`` is None, else None.
        layout: Where each coordinate lives in q and v.
        wheel_frames: Frame ids of the wheel joints.
        wheel_radius: Rolling radius r [m].
        track_width: Distance between the contact points d [m].
        gravity: Gravitational acceleration g [m/s^2].
        mesh_dirs: Directories searched for the URDF's mesh files: the
            package directories it was loaded with, then its file's directory.
    """

    def __init__(
        self,
        urdf: str,
        source: str,
        gravity: float,
        params: WipParameters | None = None,
        package_dirs: list[str | Path] | None = None,
        base_dir: Path | None = None,
    ):
        # bytes: always URDF content, never a file name (whatever the text holds)
        structure = inspect_urdf(urdf.encode("utf-8"), package_dirs=package_dirs, label=source, base_dir=base_dir)
        self.structure = structure
        self.source = source
        # where the viewer finds the meshes, as the reader did: package directories, then the URDF's own
        self.mesh_dirs = tuple(str(d) for d in (package_dirs or [])) + ((str(base_dir),) if base_dir else ())
        self.urdf = _axle_at_origin(urdf, structure)
        self.wheel_radius = structure.wheel_radius
        self.track_width = structure.track_width
        self.gravity = float(gravity)
        self.params_unavailable_reason: str | None = None
        if params is None:
            try:
                params = parameters_from_structure(structure, gravity, source)
            except NotExpressibleError as exc:
                self.params_unavailable_reason = exc.reason
        self.params = params
        self.model = _load_pinocchio_model(self.urdf, self.wheel_radius, source)
        check_models_agree(self.model, structure, source)
        self.model.gravity.linear = np.array([0.0, 0.0, -self.gravity])
        self.data = self.model.createData()
        if self.model.nv != 6:
            raise UrdfError(source, f"the Pinocchio model has nv = {self.model.nv}, expected 6")
        _check_mass_matrix(self.model, self.data, source)
        joint_ids = [self.model.getJointId(w.joint) for w in (structure.left, structure.right)]
        self.layout = CoordinateLayout(
            nq=self.model.nq,
            nv=self.model.nv,
            wheel_q=(self.model.idx_qs[joint_ids[0]], self.model.idx_qs[joint_ids[1]]),
            wheel_nq=(self.model.nqs[joint_ids[0]], self.model.nqs[joint_ids[1]]),
            wheel_v=(self.model.idx_vs[joint_ids[0]], self.model.idx_vs[joint_ids[1]]),
        )
        self.wheel_frames = WheelFrames(
            self.model.getFrameId(structure.left.joint), self.model.getFrameId(structure.right.joint)
        )
        self._outline = structure.body_outline - structure.axle_midpoint
        self._com = structure.body.com - structure.axle_midpoint
        self._reduced_dynamics: ReducedDynamics | None = None

    def __repr__(self) -> str:
        return f"WipModel(source={self.source!r}, nq={self.model.nq}, nv={self.model.nv})"

    # -- coordinates -------------------------------------------------------

    def configuration(
        self,
        x: float = 0.0,
        y: float = 0.0,
        theta: float = 0.0,
        alpha: float = 0.0,
        phi_left: float = 0.0,
        phi_right: float = 0.0,
        wheel_angles: str = "relative",
    ) -> np.ndarray:
        """Pinocchio q from the paper's coordinates (see :func:`build_configuration`)."""
        return build_configuration(self.layout, x, y, theta, alpha, phi_left, phi_right, wheel_angles)

    def actuation_matrix(self) -> np.ndarray:
        """B (nv x 2): generalized force of the motor torques (tau_left, tau_right).

        Each motor acts between the body and its wheel, so its torque enters
        the wheel joint's (relative) coordinate only; in absolute wheel
        angles this is +tau on the wheel and -tau on the pitch.
        """
        B = np.zeros((self.model.nv, 2))
        B[self.layout.wheel_v[0], 0] = 1.0
        B[self.layout.wheel_v[1], 1] = 1.0
        return B

    def generalized_torque(self, tau_left: float, tau_right: float) -> np.ndarray:
        """B tau: the motor torques as a generalized force (nv,) [N m]."""
        tau = np.zeros(self.model.nv)
        tau[self.layout.wheel_v[0]] = tau_left
        tau[self.layout.wheel_v[1]] = tau_right
        return tau

    # -- geometry checks ---------------------------------------------------

    def ground_clearance(self, alpha: float) -> float:
        """Height of the body's lowest point above the ground at pitch alpha [m].

        Uses the corners of the body's collision primitives (or its centre of
        mass when it has none). Negative means the body is through the floor.
        """
        points = self._outline if len(self._outline) else self._com[None, :]
        c, s = math.cos(alpha), math.sin(alpha)
        heights = -points[:, 0] * s + points[:, 2] * c
        return self.wheel_radius + float(np.min(heights))

    def clear_tilt_range(self) -> tuple[float, float]:
        """The interval of pitch around upright in which the body clears the ground, exactly [rad].

        Each outline point (x, z) (or the centre of mass) is at height r + rho
        cos(alpha + beta) with rho = hypot(x, z), beta = atan2(x, z); it stays
        above the ground on the arc |alpha + beta| <= acos(-r / rho) around
        upright, and the interval is the intersection of these arcs. Empty
        (lo > hi) when the body does not clear the ground upright. For fast
        checks only: :meth:`ground_clearance` stays the definition, and a
        caller near an end must ask it.

        Returns:
            (lo, hi) with ground_clearance(alpha) >= 0 for every lo <= alpha <= hi.
        """
        points = self._outline if len(self._outline) else self._com[None, :]
        r = self.wheel_radius
        lo, hi = -math.pi, math.pi
        for x, z in zip(points[:, 0].tolist(), points[:, 2].tolist(), strict=True):
            rho = math.hypot(x, z)
            if rho <= r:
                continue  # never below the ground
            beta = math.atan2(x, z)
            reach = math.acos(-r / rho)
            if abs(beta) > reach:
                return (1.0, -1.0)  # through the ground upright
            lo, hi = max(lo, -reach - beta), min(hi, reach - beta)
        return (lo, hi)

    def check_state(self, ground: bool = True, **values: float) -> None:
        """Raise :class:`StateError` unless every value is finite (and, with ``ground``, the body clears the ground).

        Args:
            ground: Also check ``alpha`` against the ground: a simulation
                starts and runs only where the body clears it, while the
                equations of motion hold at any pitch.
            **values: Named scalars; ``alpha`` [rad] is also checked against the
                ground.
        """
        for name, value in values.items():
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
                raise StateError(name, value, "a real number")
            if not math.isfinite(float(value)):
                raise StateError(name, value, "a finite number")
        if ground and "alpha" in values:
            alpha = float(values["alpha"])
            upright = self.ground_clearance(0.0)
            if upright < 0.0:
                raise StateError(
                    "alpha",
                    alpha,
                    f"a tilt at which the body clears the ground, but the body of the robot from {self.source} is "
                    f"{-upright:.3g} m below the ground even upright (its collision geometry; for WipParameters the "
                    "uniform box of body_mass and body_inertia centred com_distance above the axle)",
                )
            if self.ground_clearance(alpha) < 0.0:
                lo, hi = self.clear_tilt_range()
                raise StateError(
                    "alpha",
                    alpha,
                    f"a pitch in [{lo:.3f}, {hi:.3f}] rad, where the body clears the ground",
                )

    def tilt_limit(self) -> float:
        """Smallest |alpha| at which the body reaches the ground, forward or back [rad] (0 if it never clears it).

        From :meth:`clear_tilt_range`, the exact interval around upright: the clearance need not be
        monotonic in alpha (a tall body that clears the ground only near upright touches it again
        further on), so no bisection over [0, pi] can find it.
        """
        lo, hi = self.clear_tilt_range()
        return max(0.0, min(-lo, hi))

    # -- dynamics shortcuts -------------------------------------------------

    @property
    def reduced_dynamics(self) -> ReducedDynamics:
        """The model's :class:`wip_pin.engine.dynamics.ReducedDynamics` evaluator (built once)."""
        if self._reduced_dynamics is None:
            from wip_pin.engine.dynamics import ReducedDynamics

            self._reduced_dynamics = ReducedDynamics(self)
        return self._reduced_dynamics

    def reduced_accelerations(
        self,
        alpha: float,
        alpha_dot: float,
        forward_velocity: float,
        yaw_rate: float,
        tau_left: float,
        tau_right: float,
    ) -> tuple[float, float, float]:
        """Reduced accelerations (alpha_ddot, v_dot, theta_ddot) of the rolling WIP.

        From Pinocchio's M(q), h(q, v) projected on the constraint
        distribution D in the body-velocity basis nu = (alpha_dot, v,
        theta_dot): S^T M S nu_dot + S^T (M S_dot nu + h) = S^T B tau.

        Args:
            alpha: Pitch [rad], > 0 tilts the COM forward.
            alpha_dot: Pitch rate [rad/s].
            forward_velocity: Speed v of the axle midpoint along the heading [m/s].
            yaw_rate: theta_dot, counter-clockwise seen from above [rad/s].
            tau_left: Left motor torque [N m], > 0 drives the wheel forward
                (the body receives the reaction).
            tau_right: Right motor torque [N m].

        Returns:
            (alpha_ddot [rad/s^2], v_dot [m/s^2], theta_ddot [rad/s^2]).

        Any finite pitch is accepted, one at which the body would be through
        the ground included: the equations of motion hold there (the
        simulator, not the dynamics, stops at the ground).

        Raises:
            StateError: On a non-numeric or non-finite input, or inputs so
                large that the dynamics overflow double precision.
        """
        evaluator = self.reduced_dynamics.body_accelerations
        # From now on this instance's reduced_accelerations is the evaluator itself (the instance
        # attribute shadows this method): a call then costs no Python frame of its own, which
        # matters in a function this close to Pinocchio's own cost. Same arguments, checks, results.
        self.__dict__["reduced_accelerations"] = evaluator
        return evaluator(alpha, alpha_dot, forward_velocity, yaw_rate, tau_left, tau_right)


def load_wip(
    source: WipParameters | str | Path | bytes,
    gravity: float | None = None,
    package_dirs: list[str | Path] | None = None,
    *,
    label: str | None = None,
) -> WipModel:
    """Load a WIP into Pinocchio as the 6-DoF model q = (x, y, theta, alpha, phi1, phi2).

    Args:
        source: :class:`WipParameters` (the URDF is generated), a path to a
            URDF file, URDF text (a str holding ``<``), or URDF bytes (always
            content, never a file name: for URDF text from a file such as a
            trajectory, which must never be taken for a path).
        gravity: Gravitational acceleration [m/s^2]; defaults to the
            parameters' value, or 9.81 for a URDF.
        package_dirs: Directories for ``package://`` mesh paths.
        label: Where the robot comes from, for messages (its ``source``;
            default: the path, ``<URDF text>`` or ``<WipParameters>``), e.g.
            the parameter file the parameters were read from.

    Returns:
        The loaded :class:`WipModel`.

    Raises:
        UrdfError: When the source is not a WIP URDF this tool can model.
        ParameterError: When gravity is not a positive finite number.
    """
    if isinstance(source, WipParameters):
        params = source if gravity is None else source.with_values(gravity=gravity)
        return WipModel(build_urdf(params), label or "<WipParameters>", params.gravity, params, package_dirs)
    g = 9.81 if gravity is None else gravity
    if isinstance(g, bool) or not isinstance(g, (int, float)) or not math.isfinite(g) or g <= 0.0:
        raise ParameterError("gravity", g, "a finite number > 0 [m/s^2]")
    if isinstance(source, Path) or (isinstance(source, str) and "<" not in source):
        path = Path(source)
        text = read_urdf_text(path)
        if "<" not in text:  # WipModel would take XML-free text for a file name
            empty = " (it is empty)" if not text.strip() else ""
            raise UrdfError(str(path), f"not a URDF: the file holds no XML{empty}")
        return WipModel(text, label or str(path), g, None, package_dirs, path.resolve().parent)
    if isinstance(source, bytes):
        try:
            text = source.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise UrdfError(label or "<URDF text>", f"cannot read as UTF-8 text: {exc}") from None
        return WipModel(text, label or "<URDF text>", g, None, package_dirs)
    if isinstance(source, str):
        return WipModel(source, label or "<URDF text>", g, None, package_dirs)
    raise TypeError(f"load_wip: source must be WipParameters, a path or URDF text, not {type(source).__name__}")


__all__ = [
    "AXLE_FRAME",
    "PITCH_JOINT",
    "PLANAR_JOINT",
    "WipModel",
    "build_pinocchio_model",
    "build_root_model",
    "load_wip",
]
