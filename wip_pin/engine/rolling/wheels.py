r"""Wheels of a Pinocchio model: found from a URDF's cylinders, or named with their radius.

A wheel is a link whose collision (else visual) geometry is a cylinder; its
axle is the cylinder's axis and its centre the cylinder's centre. It turns
about that axle on a revolute or continuous joint (possibly through fixed
joints, as Upkie's tyre is fixed to its motor rotor), or it is a free-flying
body of its own (a rolling disc on a free-flyer root).

Automatic detection keeps, among the cylinders that can turn about their
own axis, those that touch the ground together at the neutral
configuration; every other candidate is reported with the reason it was not
taken (:class:`WheelReport`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from lxml import etree

from wip_pin.exceptions import ConstraintError, UrdfError
from wip_pin.robot.urdf_xml import parse_urdf_xml

#: Largest |sin| of the angle between a cylinder's axis and its joint's axis
#: for the joint to turn the cylinder about its own axis [-]: URDF angles are
#: written to ~1e-12 (pi/2 to 12 digits); a real misalignment is far larger.
AXIS_ALIGNMENT_TOLERANCE = 1e-6

#: Largest distance of the cylinder's centre from its joint's axis line,
#: relative to the radius [-] (same reason as the alignment tolerance).
AXIS_OFFSET_TOLERANCE = 1e-6

#: Wheels of one robot touch the ground together at its neutral
#: configuration: a cylinder whose lowest point is more than this above the
#: lowest candidate's is a motor, a link or an antenna, not a wheel [m].
GROUND_CONTACT_TOLERANCE = 0.02

#: Largest |axle . z| at the neutral configuration for a candidate's axle to
#: count as horizontal during detection [-] (a leaning wheel is still a
#: wheel; a cylinder standing on its end at neutral is not).
HORIZONTAL_AXLE_TOLERANCE = 0.1

_REVOLUTE_PREFIX = "JointModelR"  # JointModelRX/RY/RZ, RUBX..., RevoluteUnaligned, RevoluteUnboundedUnaligned
_FREE_FLYER = "JointModelFreeFlyer"


@dataclass(frozen=True)
class Wheel:
    """One thin rolling disc of a model.

    Attributes:
        link: Name of the wheel's link.
        joint: Name of the revolute/continuous joint turning it, or None for a
            free-flying disc (its motion is the root's).
        radius: Rolling radius r [m].
        axis_in_link: Unit axle direction in the frame ``frame_id``.
        frame_id: Pinocchio frame on the wheel whose origin is the wheel centre
            (the link's own frame, or one added at the cylinder's centre).
        joint_id: Pinocchio joint that moves the wheel's frame.
    """

    link: str
    joint: str | None
    radius: float
    axis_in_link: np.ndarray
    frame_id: int
    joint_id: int


@dataclass(frozen=True)
class WheelReport:
    """What detection found: the wheels taken and, for every other candidate, why not.

    Attributes:
        wheels: The wheels, in URDF order.
        rejected: (link, reason) for each cylinder that was not taken.
    """

    wheels: tuple[Wheel, ...]
    rejected: tuple[tuple[str, str], ...] = field(default_factory=tuple)

    def lines(self) -> list[str]:
        """Human-readable lines: one per wheel found, one per candidate rejected."""
        out = [f"wheel {w.link}: joint {w.joint or '(free-flying)'}, radius {w.radius:.6g} m" for w in self.wheels]
        out += [f"not a wheel: {link}: {reason}" for link, reason in self.rejected]
        return out


@dataclass(frozen=True)
class _Cylinder:
    link: str
    radius: float
    axis: np.ndarray  # in the link frame
    centre: np.ndarray  # in the link frame [m]
    source: str  # "collision" or "visual"


def _rpy_matrix(text: str | None) -> np.ndarray:
    if not text:
        return np.eye(3)
    roll, pitch, yaw = (float(x) for x in text.split())
    return pin.rpy.rpyToMatrix(roll, pitch, yaw)


def _vector(text: str | None) -> np.ndarray:
    return np.array([float(x) for x in text.split()]) if text else np.zeros(3)


def read_cylinders(urdf_text: str, source: str = "URDF") -> dict[str, _Cylinder]:
    """The first cylinder of each link (collision, else visual), in the link's frame.

    Raises:
        UrdfError: When the text is not XML, or a cylinder has no valid radius.
    """
    root = parse_urdf_xml(source, urdf_text.encode("utf-8"))  # the strict parse every URDF reader shares
    cylinders: dict[str, _Cylinder] = {}
    for link in root.findall("link"):
        name = link.get("name", "")
        for kind in ("collision", "visual"):
            found = _first_cylinder(link, kind, name, source)
            if found is not None:
                cylinders[name] = found
                break
    return cylinders


def _first_cylinder(link: etree._Element, kind: str, name: str, source: str) -> _Cylinder | None:
    for element in link.findall(kind):
        cylinder = element.find("geometry/cylinder")
        if cylinder is None:
            continue
        text = cylinder.get("radius")
        try:
            radius = float(text) if text is not None else math.nan
        except ValueError:
            radius = math.nan
        if not (math.isfinite(radius) and radius > 0.0):
            raise UrdfError(source, f"link '{name}': {kind} cylinder radius {text!r}: expected a positive number [m]")
        origin = element.find("origin")
        rotation = _rpy_matrix(origin.get("rpy") if origin is not None else None)
        centre = _vector(origin.get("xyz") if origin is not None else None)
        return _Cylinder(name, radius, rotation[:, 2].copy(), centre, kind)
    return None


def _joint_axis_in_joint(model: pin.Model, joint_id: int) -> np.ndarray:
    """Unit rotation axis of a one-DoF revolute joint, in its own frame (from its motion subspace)."""
    data = model.createData()
    q = pin.neutral(model)
    pin.computeJointJacobians(model, data, q)
    J = pin.getJointJacobian(model, data, joint_id, pin.LOCAL)
    axis = J[3:, model.joints[joint_id].idx_v]
    return axis / np.linalg.norm(axis)


def _add_centre_frame(model: pin.Model, frame_id: int, centre: np.ndarray) -> int:
    """A frame at the cylinder's centre, with the link's axes (the link frame itself if they coincide)."""
    if np.linalg.norm(centre) == 0.0:
        return frame_id
    parent = model.frames[frame_id]
    placement = parent.placement * pin.SE3(np.eye(3), centre)
    name = f"{parent.name}_wheel_centre"
    if model.existFrame(name):
        return model.getFrameId(name)
    return model.addFrame(pin.Frame(name, parent.parentJoint, frame_id, placement, pin.FrameType.OP_FRAME))


def _link_frame(model: pin.Model, link: str) -> int:
    if not model.existFrame(link, pin.FrameType.BODY):
        raise UrdfError(link, "no such link in the model")
    return model.getFrameId(link, pin.FrameType.BODY)


def _check_turns_about_axis(model: pin.Model, frame_id: int, axis: np.ndarray, centre: np.ndarray) -> str | None:
    """None if the frame's joint turns the cylinder about its own axis, else the reason it does not."""
    frame = model.frames[frame_id]
    joint_id = frame.parentJoint
    shortname = model.joints[joint_id].shortname()
    if joint_id == 0:
        return "fixed to the world (a fixed root): it cannot roll"
    if shortname == _FREE_FLYER:
        return None
    if not shortname.startswith(_REVOLUTE_PREFIX):
        return f"moved by joint '{model.names[joint_id]}' of type {shortname}, not a revolute or continuous joint"
    rotation = frame.placement.rotation  # link axes in the joint frame
    joint_axis = rotation.T @ _joint_axis_in_joint(model, joint_id)
    if np.linalg.norm(np.cross(joint_axis, axis)) > AXIS_ALIGNMENT_TOLERANCE:
        return (
            f"joint '{model.names[joint_id]}' turns about {np.round(joint_axis, 6).tolist()} in the link frame, "
            f"not along its cylinder's axis {np.round(axis, 6).tolist()}"
        )
    joint_origin = -rotation.T @ frame.placement.translation  # joint origin in the link frame
    offset = centre - joint_origin
    if np.linalg.norm(offset - (offset @ axis) * axis) > AXIS_OFFSET_TOLERANCE * max(
        1.0, float(np.linalg.norm(centre))
    ):
        return f"its cylinder's centre is off the axis of joint '{model.names[joint_id]}'"
    return None


def _make_wheel(model: pin.Model, link: str, radius: float, axis: np.ndarray, centre: np.ndarray) -> Wheel:
    link_frame = _link_frame(model, link)
    joint_id = model.frames[link_frame].parentJoint
    frame_id = _add_centre_frame(model, link_frame, centre)
    free = model.joints[joint_id].shortname() == _FREE_FLYER
    joint = None if free else model.names[joint_id]
    axis = axis / np.linalg.norm(axis)
    if model.joints[joint_id].shortname().startswith(_REVOLUTE_PREFIX):
        # the axle points along the joint's axis, so that a positive joint rate rolls the wheel along +t
        joint_axis = model.frames[link_frame].placement.rotation.T @ _joint_axis_in_joint(model, joint_id)
        axis = axis if axis @ joint_axis > 0.0 else -axis
    return Wheel(link, joint, float(radius), axis, frame_id, joint_id)


def detect_wheels(model: pin.Model, urdf_text: str, source: str = "URDF") -> WheelReport:
    """Find the wheels of a model built from ``urdf_text`` (adds centre frames to ``model``).

    Candidates are links with a cylinder. A candidate is taken when its joint
    turns it about the cylinder's axis (or it is the body of a free-flyer
    root and no jointed wheel exists), its axle is near horizontal at the
    neutral configuration, and its lowest point is within
    :data:`GROUND_CONTACT_TOLERANCE` of the lowest such candidate's.

    Raises:
        UrdfError: When no cylinder is a wheel (the reasons are in the message).
    """
    cylinders = read_cylinders(urdf_text, source)
    rejected: list[tuple[str, str]] = []
    jointed: list[_Cylinder] = []
    free: list[_Cylinder] = []
    for cylinder in cylinders.values():
        if not model.existFrame(cylinder.link, pin.FrameType.BODY):
            rejected.append((cylinder.link, "not a body of the Pinocchio model"))
            continue
        frame_id = _link_frame(model, cylinder.link)
        reason = _check_turns_about_axis(model, frame_id, cylinder.axis, cylinder.centre)
        if reason is not None:
            rejected.append((cylinder.link, reason))
        elif model.joints[model.frames[frame_id].parentJoint].shortname() == _FREE_FLYER:
            free.append(cylinder)
        else:
            jointed.append(cylinder)
    candidates = jointed
    for cylinder in free if jointed else ():
        rejected.append((cylinder.link, "rigid to the floating base, which has wheels on joints"))
    if not jointed:
        candidates = free
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    lowest: dict[str, float] = {}
    for cylinder in candidates:
        placement = data.oMf[_link_frame(model, cylinder.link)]
        axle = placement.rotation @ cylinder.axis
        centre = placement.act(cylinder.centre)
        if jointed and abs(axle[2]) > HORIZONTAL_AXLE_TOLERANCE:
            reason = f"its axle is not horizontal at the neutral configuration (z {axle[2]:.3g})"
            rejected.append((cylinder.link, reason))
            continue
        lowest[cylinder.link] = centre[2] - cylinder.radius * math.sqrt(max(0.0, 1.0 - axle[2] ** 2))
    floor = min(lowest.values(), default=math.nan)
    wheels = []
    lowest_on_joint: dict[int, str] = {}
    for link, _height in sorted(lowest.items(), key=lambda item: item[1]):
        lowest_on_joint.setdefault(model.frames[_link_frame(model, link)].parentJoint, link)
    for cylinder in candidates:
        if cylinder.link not in lowest:
            continue
        height = lowest[cylinder.link] - floor
        joint_id = model.frames[_link_frame(model, cylinder.link)].parentJoint
        if height > GROUND_CONTACT_TOLERANCE:
            rejected.append((cylinder.link, f"its lowest point is {height:.3g} m above the lowest wheel's"))
            continue
        if lowest_on_joint[joint_id] != cylinder.link:
            reason = f"turns with the larger wheel '{lowest_on_joint[joint_id]}' (a hub or rotor)"
            rejected.append((cylinder.link, reason))
            continue
        wheels.append(_make_wheel(model, cylinder.link, cylinder.radius, cylinder.axis, cylinder.centre))
    if not wheels:
        reasons = "; ".join(f"{link}: {why}" for link, why in rejected) or "no link has a cylinder geometry"
        raise UrdfError(source, f"no wheel found ({reasons}); name the wheels with their radius")
    return WheelReport(tuple(wheels), tuple(rejected))


def _link_of_joint(model: pin.Model, joint: str) -> str:
    joint_id = model.getJointId(joint)
    for frame in model.frames:
        if frame.type == pin.FrameType.BODY and frame.parentJoint == joint_id:
            return frame.name
    raise UrdfError(joint, "joint has no child link")


def _body_links(model: pin.Model, joint_id: int) -> list[str]:
    return [f.name for f in model.frames if f.type == pin.FrameType.BODY and f.parentJoint == joint_id]


def named_wheels(
    model: pin.Model, names: list[str | tuple[str, float]], urdf_text: str | None, source: str = "model"
) -> WheelReport:
    """Wheels named explicitly: joint or link names (radius from the cylinder), or (name, radius) pairs.

    A joint's wheel is the link it moves that carries a cylinder (through
    fixed joints); with a radius given and no cylinder, the axle is the
    joint's axis and the centre the joint's origin.

    Raises:
        UrdfError: For an unknown name, a wheel with no radius, or a joint
            whose axis is not along its cylinder.
    """
    cylinders = read_cylinders(urdf_text, source) if urdf_text is not None else {}
    wheels = []
    for entry in names:
        name, radius = (entry, None) if isinstance(entry, str) else (entry[0], float(entry[1]))
        if radius is not None and not (math.isfinite(radius) and radius > 0.0):
            raise UrdfError(source, f"wheel '{name}': radius {radius!r}: expected a positive number [m]")
        if model.existFrame(name, pin.FrameType.BODY):
            links = [name]
        elif model.existJointName(name):
            links = _body_links(model, model.getJointId(name))
        else:
            joints = [n for n in model.names[1:]]
            raise UrdfError(source, f"wheel '{name}' is neither a link nor a joint (joints: {', '.join(joints)})")
        with_cylinder = [link for link in links if link in cylinders]
        if with_cylinder:
            cylinder = cylinders[with_cylinder[0]]
            frame_id = _link_frame(model, cylinder.link)
            reason = _check_turns_about_axis(model, frame_id, cylinder.axis, cylinder.centre)
            if reason is not None:
                raise UrdfError(source, f"wheel '{name}' ({cylinder.link}): {reason}")
            wheel = _make_wheel(model, cylinder.link, radius or cylinder.radius, cylinder.axis, cylinder.centre)
        elif radius is None:
            raise UrdfError(source, f"wheel '{name}' has no cylinder geometry: give its radius as NAME:RADIUS")
        else:
            wheel = _wheel_from_joint(model, links[0], radius, source)
        wheels.append(wheel)
    if not wheels:
        raise UrdfError(source, "no wheel named")
    return WheelReport(tuple(wheels))


def _wheel_from_joint(model: pin.Model, link: str, radius: float, source: str) -> Wheel:
    frame_id = _link_frame(model, link)
    frame = model.frames[frame_id]
    shortname = model.joints[frame.parentJoint].shortname()
    if not shortname.startswith(_REVOLUTE_PREFIX):
        raise UrdfError(source, f"wheel '{link}' has no cylinder and its joint is {shortname}: its axle is unknown")
    axis = frame.placement.rotation.T @ _joint_axis_in_joint(model, frame.parentJoint)
    centre = -frame.placement.rotation.T @ frame.placement.translation
    return _make_wheel(model, link, radius, axis, centre)


def check_wheels_distinct(wheels: tuple[Wheel, ...]) -> None:
    """Raise :class:`ConstraintError` when one link is named twice."""
    links = [w.link for w in wheels]
    for link in links:
        if links.count(link) > 1:
            raise ConstraintError(f"wheel '{link}' is named twice")


__all__ = [
    "AXIS_ALIGNMENT_TOLERANCE",
    "AXIS_OFFSET_TOLERANCE",
    "GROUND_CONTACT_TOLERANCE",
    "HORIZONTAL_AXLE_TOLERANCE",
    "Wheel",
    "WheelReport",
    "check_wheels_distinct",
    "detect_wheels",
    "named_wheels",
    "read_cylinders",
]
