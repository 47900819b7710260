"""Which robot a trajectory file is replayed with, and refusal of the wrong one.

A trajectory file stores its robot's URDF, so by default it is replayed
with that robot. A user who names a robot (``--params`` / ``--urdf``) gets
it only if it is the same robot: same parameters when both can be expressed
as :class:`~wip_pin.WipParameters`, else the same Pinocchio model (joints,
placements, inertias, wheel geometry).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from wip_pin.engine.coordinates import Q_COS_THETA
from wip_pin.engine.model import WipModel, load_wip
from wip_pin.exceptions import TrajectoryFileError, WipError
from wip_pin.simulation.trajectory import Trajectory

#: Largest relative difference between two numbers of "the same robot" [-].
#: Parameters go through URDF and TOML as shortest round-trip decimals, so
#: the same robot compares equal to rounding; any real change is far larger.
SAME_ROBOT_TOLERANCE = 1e-9

#: Largest |cos^2 + sin^2 - 1| of a (cos, sin) pair of q in a trajectory
#: file [-]. wip_pin writes exact cos and sin (rounding ~1e-16); a file from
#: a single-precision writer is still within ~1e-7; an angle written into a
#: cos/sin slot is off by order one.
UNIT_PAIR_TOLERANCE = 1e-6


def _close(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        return False
    scale = max(float(np.max(np.abs(a), initial=0.0)), float(np.max(np.abs(b), initial=0.0)), 1e-300)
    return bool(np.max(np.abs(a - b), initial=0.0) <= SAME_ROBOT_TOLERANCE * scale)


def describe_robot_difference(given: WipModel, stored: WipModel) -> str | None:
    """What differs between two robots, in words, or None when they are the same."""
    if given.params is not None and stored.params is not None:
        differences = [
            f"{f.name} {getattr(stored.params, f.name)!r} in the file, {getattr(given.params, f.name)!r} given"
            for f in dataclasses.fields(given.params)
            if not _close(getattr(given.params, f.name), getattr(stored.params, f.name))
        ]
        return "; ".join(differences) or None
    a, b = given.model, stored.model
    if (a.nq, a.nv, a.njoints) != (b.nq, b.nv, b.njoints):
        return f"{b.njoints - 1} joints (nq {b.nq}) in the file, {a.njoints - 1} (nq {a.nq}) given"
    for i in range(1, a.njoints):
        name = b.names[i]
        if not _close(a.jointPlacements[i].homogeneous, b.jointPlacements[i].homogeneous):
            return f"the placement of joint '{name}' differs"
        ia, ib = a.inertias[i], b.inertias[i]
        if not (_close(ia.mass, ib.mass) and _close(ia.lever, ib.lever) and _close(ia.inertia, ib.inertia)):
            return f"the inertia carried by joint '{name}' differs (mass {ib.mass!r} kg in the file, {ia.mass!r} given)"
    if not _close([given.wheel_radius, given.track_width], [stored.wheel_radius, stored.track_width]):
        return (
            f"wheel radius / track width {stored.wheel_radius!r} / {stored.track_width!r} m in the file, "
            f"{given.wheel_radius!r} / {given.track_width!r} given"
        )
    if not _close(given.gravity, stored.gravity):
        return f"gravity {stored.gravity!r} in the file, {given.gravity!r} given"
    return None


def _check_unit_pairs(trajectory: Trajectory, path: str, wip: WipModel) -> None:
    """Raise :class:`TrajectoryFileError` unless every (cos, sin) pair of q has unit norm."""
    pairs = {"heading (cos theta, sin theta)": Q_COS_THETA}
    for side, index, size in zip(("left", "right"), wip.layout.wheel_q, wip.layout.wheel_nq, strict=True):
        if size == 2:
            pairs[f"{side} wheel (cos phi, sin phi)"] = index
    for name, index in pairs.items():
        norms = np.hypot(trajectory.q[:, index], trajectory.q[:, index + 1])
        worst = int(np.argmax(np.abs(norms - 1.0)))
        if abs(norms[worst] - 1.0) > UNIT_PAIR_TOLERANCE:
            raise TrajectoryFileError(
                path,
                f"its configurations are not valid Pinocchio q: the {name} pair in columns {index}, {index + 1} "
                f"has norm {norms[worst]:.6g} at sample {worst}, expected 1 (see wip_pin.engine.coordinates)",
            )


def load_trajectory_robot(
    trajectory: Trajectory, path: str, given: WipModel | None = None, package_dirs: list[str | Path] | None = None
) -> WipModel:
    """The robot to replay ``trajectory`` (read from ``path``) with.

    Args:
        trajectory: The loaded trajectory.
        path: Its file, for messages.
        given: The robot the user named, or None for the one stored in the file.
        package_dirs: Directories for the stored robot's ``package://`` (and
            relative) mesh paths.

    Returns:
        ``given`` when it is the file's robot, else the stored robot.

    Raises:
        TrajectoryFileError: When the stored robot cannot be loaded, does not
            fit the configurations, or differs from ``given``.
    """
    try:
        stored = load_wip(trajectory.urdf.encode("utf-8"), gravity=trajectory.gravity, package_dirs=package_dirs)
    except WipError as exc:
        raise TrajectoryFileError(path, f"the robot stored in it cannot be loaded ({exc})") from None
    if trajectory.q.shape[1] != stored.model.nq:
        raise TrajectoryFileError(
            path, f"its configurations have {trajectory.q.shape[1]} columns but its robot has nq = {stored.model.nq}"
        )
    _check_unit_pairs(trajectory, path, stored)
    if given is None:
        return stored
    difference = describe_robot_difference(given, stored)
    if difference is not None:
        raise TrajectoryFileError(
            path,
            f"written for another robot than {given.source} ({difference}); "
            "omit --params/--urdf to replay the robot stored in the file",
        )
    return given


__all__ = ["SAME_ROBOT_TOLERANCE", "UNIT_PAIR_TOLERANCE", "describe_robot_difference", "load_trajectory_robot"]
