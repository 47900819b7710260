r"""Rolling-without-slipping constraints of any wheeled Pinocchio model (the benchmarks' larger robot).

The same contact kinematics as :mod:`wip_pin.engine.constraints`, for any number
of wheels on any model: the material point of wheel w at its ground
contact has velocity J_c v with

    J_c = J_v - [-r z]_x J_omega

from the wheel frame's LOCAL_WORLD_ALIGNED Jacobian (r the rolling radius,
z the upward vertical, the wheel's axle horizontal). Each wheel gives a
longitudinal row (along axle x z) and a lateral row (along the axle);
coaxial wheels share their lateral row, so the rows are reduced to an
orthonormal basis of their span (SVD): A (k x nv), A v = 0.

:class:`RollingDynamics` is the analogue of
:class:`wip_pin.engine.dynamics.ReducedDynamics` for such a model: when A does not
depend on q and the drift A_dot v vanishes (a planar root joint with the
wheels on the base, as on TIAGo's differential-drive base), the constrained
dynamics is one KKT solve with the constant A
(:func:`wip_pin.engine.kkt.compute_constrained_accelerations`).
:func:`compute_projected_accelerations` is the second path, the explicit
projection S^T M S nu_dot = S^T (tau - h) on an orthonormal basis S of
ker A.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from wip_pin.engine.kkt import compute_constrained_accelerations
from wip_pin.exceptions import ConstraintError, UrdfError

#: Singular values of the stacked contact rows below this fraction of the
#: largest are rounding: coaxial wheels' lateral rows agree to ~1e-16 [-].
RANK_TOLERANCE = 1e-9

#: Largest change of A between configurations, or drift, accepted for the
#: constraints to count as constant (rounding of the frame Jacobians) [-].
CONSTANT_TOLERANCE = 1e-12

#: Largest |axle . z| for a wheel axle to count as horizontal [-].
HORIZONTAL_TOLERANCE = 1e-9

_Z = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class RollingWheel:
    """One wheel rolling on the ground plane z = 0.

    Attributes:
        frame: Pinocchio id of a frame on the wheel whose origin is the wheel centre.
        axis: The wheel's axle in that frame (unit vector).
        radius: Rolling radius [m].
    """

    frame: int
    axis: np.ndarray
    radius: float


def _skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def compute_contact_rows(model: pin.Model, data: pin.Data, q: np.ndarray, wheels: list[RollingWheel]) -> np.ndarray:
    """Longitudinal and lateral no-slip rows of every wheel (2 * len(wheels) x nv).

    Raises:
        ConstraintError: When a wheel's axle is not horizontal.
    """
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    rows = []
    for wheel in wheels:
        axle = data.oMf[wheel.frame].rotation @ wheel.axis
        if abs(axle @ _Z) > HORIZONTAL_TOLERANCE:
            raise ConstraintError(f"wheel frame {wheel.frame}: axle {axle} is not horizontal")
        offset = -wheel.radius * _Z
        J = pin.getFrameJacobian(model, data, wheel.frame, pin.LOCAL_WORLD_ALIGNED)
        contact = J[:3] - _skew(offset) @ J[3:]
        forward = np.cross(axle, _Z)
        forward /= np.linalg.norm(forward)
        rows.append(forward @ contact)
        rows.append(np.cross(_Z, forward) @ contact)
    return np.array(rows)


def compute_rolling_constraints(
    model: pin.Model, data: pin.Data, q: np.ndarray, wheels: list[RollingWheel]
) -> np.ndarray:
    """A (k x nv): an orthonormal basis of the span of the no-slip rows (coaxial wheels share a lateral row)."""
    rows = compute_contact_rows(model, data, q, wheels)
    _, singular, vt = np.linalg.svd(rows, full_matrices=False)
    rank = int(np.sum(singular > RANK_TOLERANCE * singular[0]))
    return vt[:rank]


def compute_rolling_drift(
    model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray, wheels: list[RollingWheel]
) -> np.ndarray:
    r"""The velocity-product part of d/dt (contact rows v) (2 len(wheels),), rows as :func:`compute_contact_rows`.

    As :func:`wip_pin.engine.constraints.compute_constraint_drift`: n_dot^T c + n^T
    (a_centre + omega_dot x (-r z)) from Pinocchio's forward kinematics at
    zero joint acceleration, n_dot = omega x n for the directions turning
    with the axle.
    """
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    out = []
    for wheel in wheels:
        axle = data.oMf[wheel.frame].rotation @ wheel.axis
        offset = -wheel.radius * _Z
        velocity = pin.getFrameVelocity(model, data, wheel.frame, pin.LOCAL_WORLD_ALIGNED)
        acceleration = pin.getFrameClassicalAcceleration(model, data, wheel.frame, pin.LOCAL_WORLD_ALIGNED)
        omega = velocity.angular
        contact_velocity = velocity.linear + np.cross(omega, offset)
        contact_drift = acceleration.linear + np.cross(acceleration.angular, offset)
        forward = np.cross(axle, _Z)
        norm = np.linalg.norm(forward)
        forward = forward / norm
        forward_rate = np.cross(np.cross(omega, axle), _Z) / norm
        forward_rate -= (forward_rate @ forward) * forward
        lateral, lateral_rate = np.cross(_Z, forward), np.cross(_Z, forward_rate)
        out.append(forward_rate @ contact_velocity + forward @ contact_drift)
        out.append(lateral_rate @ contact_velocity + lateral @ contact_drift)
    return np.array(out)


def compute_distribution_basis(A: np.ndarray) -> np.ndarray:
    """S (nv x (nv - k)): an orthonormal basis of ker A (SVD)."""
    _, _, vt = np.linalg.svd(A)
    return vt[A.shape[0] :].T.copy()


def compute_projected_accelerations(
    model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray, tau: np.ndarray, S: np.ndarray
) -> np.ndarray:
    """Joint acceleration a = S nu_dot with S^T M S nu_dot = S^T (tau - h), S constant (the second path)."""
    M = pin.crba(model, data, q)
    h = pin.nonLinearEffects(model, data, q, v)
    nu_dot = np.linalg.solve(S.T @ M @ S, S.T @ (tau - h))
    return S @ nu_dot


class RollingDynamics:
    """Constrained accelerations of a wheeled model with constant rolling constraints, in one KKT solve.

    Args:
        model: Pinocchio model (its planar root on the ground plane).
        wheels: The rolling wheels.
        samples: Random configurations at which the constancy of A and the
            vanishing of the drift are checked.
        seed: Seed of those configurations.

    Raises:
        ConstraintError: When A depends on q or the drift does not vanish.
    """

    def __init__(self, model: pin.Model, wheels: list[RollingWheel], samples: int = 4, seed: int = 0):
        self.model, self.data = model, model.createData()
        self.wheels = list(wheels)
        q0 = pin.neutral(model)
        self.A = np.ascontiguousarray(compute_rolling_constraints(model, self.data, q0, self.wheels))
        rng = np.random.default_rng(seed)
        for _ in range(samples):
            q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
            v = rng.normal(size=model.nv)
            A = compute_rolling_constraints(model, self.data, q, self.wheels)
            # same row space: A0 projected on the span of A is A0 itself
            changed = np.max(np.abs(self.A - self.A @ A.T @ A))
            drift = np.max(np.abs(compute_rolling_drift(model, self.data, q, v, self.wheels)))
            if changed > CONSTANT_TOLERANCE or drift > CONSTANT_TOLERANCE * (1.0 + np.abs(v).max() ** 2):
                raise ConstraintError("the rolling constraints of this model depend on q")
        self.S = compute_distribution_basis(self.A)
        self._zero_drift = np.zeros(self.A.shape[0])

    def accelerations(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Joint acceleration (nv,) at (q, v in ker A, generalized force tau).

        The KKT solve reads M and h from data: ``crba`` and
        ``nonLinearEffects`` compute just those.
        """
        model, data = self.model, self.data
        pin.crba(model, data, q)
        pin.nonLinearEffects(model, data, q, v)
        return compute_constrained_accelerations(model, data, tau, self.A, self._zero_drift)


def example_robot_data_dir() -> Path:
    """``<site-packages>/cmeel.prefix/share/example-robot-data/robots`` (example-robot-data 6 ships data only)."""
    import cmeel  # installed with pin; its prefix holds example-robot-data's files

    candidates = [Path(p) / "share" / "example-robot-data" / "robots" for p in _cmeel_prefixes(cmeel)]
    for candidate in candidates:
        if candidate.is_dir():
            return candidate
    raise UrdfError(
        "example-robot-data", "its robots folder is not under the cmeel prefix (pip install example-robot-data)"
    )


def _cmeel_prefixes(cmeel_module) -> list[Path]:
    prefixes = []
    for entry in getattr(cmeel_module, "__path__", []):
        prefixes.append(Path(entry).parent / "cmeel.prefix")
    import sysconfig

    prefixes.append(Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix")
    return prefixes


#: TIAGo's driven wheels (PMB2 base) in tiago.urdf; the casters are fixed joints there.
TIAGO_WHEEL_JOINTS = ("wheel_left_joint", "wheel_right_joint")


def load_tiago_rolling() -> tuple[pin.Model, list[RollingWheel]]:
    """TIAGo (example-robot-data ``tiago.urdf``) on a planar root joint, with its two driven wheels.

    Each wheel's radius is the height of its centre above the ground (the
    planar joint's plane) at the neutral configuration; its axle is the
    joint's z axis (``<axis xyz="0 0 1"/>``).
    """
    path = example_robot_data_dir() / "tiago_description" / "robots" / "tiago.urdf"
    if not path.is_file():
        raise UrdfError(str(path), "TIAGo's URDF is missing from example-robot-data")
    model = pin.buildModelFromUrdf(str(path), pin.JointModelPlanar())
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    wheels = []
    for name in TIAGO_WHEEL_JOINTS:
        frame = model.getFrameId(name)
        wheels.append(RollingWheel(frame, np.array([0.0, 0.0, 1.0]), float(data.oMf[frame].translation[2])))
    return model, wheels


__all__ = [
    "RollingDynamics",
    "RollingWheel",
    "compute_contact_rows",
    "compute_distribution_basis",
    "compute_projected_accelerations",
    "compute_rolling_constraints",
    "compute_rolling_drift",
    "example_robot_data_dir",
    "load_tiago_rolling",
]
