"""The Whipple bicycle as a rolling model: :func:`load_whipple` and :class:`WhippleModel`.

Everything dynamic comes from the general rolling engine
(:mod:`wip_pin.engine.rolling`) applied to the bicycle's URDF: a free-flyer
root on the rear frame, the two knife-edge wheels found from their
cylinders, each with its contact-height row and two no-slip rows. This
module only maps states to and from Moore's coordinates (:mod:`wip_pin.bicycle.moore`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from wip_pin.bicycle.moore import MooreLayout, roll_torque_force
from wip_pin.bicycle.parameters import WhippleParameters
from wip_pin.bicycle.urdf import (
    FRONT_WHEEL_JOINT,
    REAR_WHEEL_JOINT,
    STEER_JOINT,
    build_whipple_urdf,
    read_whipple_parameters,
)
from wip_pin.engine.rolling import (
    RollingData,
    RollingModel,
    compute_contact_heights,
    constraint_matrix,
    forward_dynamics,
    load_rolling_model,
)
from wip_pin.exceptions import StateError
from wip_pin.robot.urdf_xml import read_urdf_text

#: Largest front contact height accepted from the pitch solve [m]: Brent's
#: method stops at a few ulps of the pitch (~1e-16 rad), i.e. ~1e-16 m.
PITCH_HEIGHT_TOLERANCE = 1e-13

#: Pitch bracket around lambda searched for the front contact [rad]: wide
#: enough for any roll and steer a bicycle survives, narrow enough to exclude
#: the second, upside-down root.
PITCH_BRACKET = math.pi / 4.0

#: Largest residual of the dependent rates' solve, relative to the rates [-]:
#: the system is consistent, so rounding only.
DEPENDENT_RATE_TOLERANCE = 1e-10

#: Moore's independent rates (indices into u): roll rate u4, rear wheel rate u6, steer rate u7.
INDEPENDENT_RATES = (3, 5, 6)
#: Moore's dependent rates: u1, u2 (rear contact), u3 (yaw), u5 (pitch), u8 (front wheel).
DEPENDENT_RATES = (0, 1, 2, 4, 7)


@dataclass(frozen=True)
class WhippleModel:
    """The bicycle: its parameters, URDF, rolling model and Moore-coordinate layout.

    Attributes:
        params: The bicycle's parameters (Meijaard et al. 2007 names).
        urdf: The URDF text the model was built from.
        rolling: The rolling engine's model (free-flyer root, two wheels, six rows).
        layout: Joint indices and geometry of the Moore map.
    """

    params: WhippleParameters
    urdf: str
    rolling: RollingModel
    layout: MooreLayout

    def create_data(self) -> RollingData:
        """A work space for this model's evaluations (one per thread)."""
        return self.rolling.create_data()

    def front_contact_height(self, data: RollingData, moore_q: np.ndarray) -> float:
        """Height of the front wheel's contact point above the ground [m] at Moore's q."""
        q = self.layout.configuration(moore_q)
        heights = compute_contact_heights(
            self.rolling.model, data.data, self.rolling.wheels, q, self.rolling.ground_height
        )
        return float(heights[self._front_wheel])

    @property
    def _front_wheel(self) -> int:
        return next(i for i, w in enumerate(self.rolling.wheels) if w.joint == FRONT_WHEEL_JOINT)

    def solve_pitch(self, data: RollingData, yaw: float, roll: float, steer: float) -> float:
        """Moore's pitch q5 [rad] that puts the front wheel on the ground (lambda when upright).

        Raises:
            StateError: When no pitch within PITCH_BRACKET of lambda does (roll or steer too large).
        """
        lam = self.params.lam

        def height(pitch: float) -> float:
            return self.front_contact_height(data, np.array([0.0, 0.0, yaw, roll, pitch, 0.0, steer, 0.0]))

        low, high = lam - PITCH_BRACKET, lam + PITCH_BRACKET
        if height(low) * height(high) > 0.0:
            raise StateError("roll, steer", (roll, steer), "angles at which the front wheel can touch the ground")
        pitch = brentq(height, low, high, xtol=1e-300, rtol=4.0 * np.finfo(float).eps, maxiter=200)
        if abs(height(pitch)) > PITCH_HEIGHT_TOLERANCE:
            raise StateError("roll, steer", (roll, steer), "angles at which the front wheel can touch the ground")
        return float(pitch)

    def dependent_rates(self, data: RollingData, moore_q: np.ndarray, independent: np.ndarray) -> np.ndarray:
        """Moore's u (8,) with u4, u6, u7 = ``independent`` and the others from the rolling constraints."""
        B = self.layout.velocity_matrix(moore_q)
        AB = constraint_matrix(self.rolling, data, self.layout.configuration(moore_q)) @ B
        ind, dep = list(INDEPENDENT_RATES), list(DEPENDENT_RATES)
        rhs = -AB[:, ind] @ np.asarray(independent, dtype=float)
        solution, *_ = np.linalg.lstsq(AB[:, dep], rhs, rcond=None)
        residual = float(np.linalg.norm(AB[:, dep] @ solution - rhs))
        scale = max(1.0, float(np.linalg.norm(rhs)))
        if residual > DEPENDENT_RATE_TOLERANCE * scale:
            raise StateError("rates", independent.tolist(), "rates compatible with rolling at this configuration")
        u = np.zeros(8)
        u[ind] = independent
        u[dep] = solution
        return u

    def generalized_force(
        self, q: np.ndarray, steer_torque: float = 0.0, rear_wheel_torque: float = 0.0, roll_torque: float = 0.0
    ) -> np.ndarray:
        """Pinocchio's tau (9,) of torques conjugate to Moore's q7 (steer), q6 (rear wheel) and q4 (roll) [N m].

        The steer torque acts between the rear frame and the fork about the
        steer axis (positive steering right, the benchmark's T_delta); the
        rear wheel torque between the rear frame and the wheel (positive
        about Moore's c2, i.e. braking forward motion); the roll torque is a
        couple on the rear frame about the roll axis (the benchmark's T_phi).
        """
        tau = roll_torque_force(self.layout, q, roll_torque)
        tau[self.layout.steer_v] -= steer_torque
        tau[self.layout.rear_v] -= rear_wheel_torque
        return tau

    def moore_accelerations(
        self,
        data: RollingData,
        moore_q: np.ndarray,
        moore_u: np.ndarray,
        steer_torque: float = 0.0,
        rear_wheel_torque: float = 0.0,
        roll_torque: float = 0.0,
    ) -> np.ndarray:
        """Moore's u_dot (8,) from the engine's reduced dynamics at Moore's (q, u)."""
        q = self.layout.configuration(moore_q)
        v = self.layout.velocity(moore_q, moore_u)
        tau = self.generalized_force(q, steer_torque, rear_wheel_torque, roll_torque)
        v_dot = forward_dynamics(self.rolling, data, q, v, tau)
        return self.layout.accelerations(q, v, v_dot)

    def moore_state(
        self,
        yaw: float,
        roll: float,
        steer: float,
        roll_rate: float,
        rear_wheel_rate: float,
        steer_rate: float,
        steer_torque: float = 0.0,
        rear_wheel_torque: float = 0.0,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A state in Moore's coordinates: (q, u, u_dot), three arrays of eight.

        The rear contact is at the origin and the wheel angles are zero; the
        pitch q5 is solved from the front contact; u1, u2, u3, u5, u8 follow
        from the rolling constraints; u_dot from the engine's dynamics.

        Args:
            yaw: q3 [rad].
            roll: q4 [rad] (positive leaning right).
            steer: q7 [rad] (positive steering right).
            roll_rate: u4 [rad/s].
            rear_wheel_rate: u6 [rad/s] (negative rolling forward: the speed is -u6 r_R).
            steer_rate: u7 [rad/s].
            steer_torque: Steer torque [N m] (see :meth:`generalized_force`).
            rear_wheel_torque: Rear wheel torque [N m].

        Raises:
            StateError: A non-finite input, or a roll and steer with no pitch touching the ground.
        """
        inputs = {"yaw": yaw, "roll": roll, "steer": steer, "roll_rate": roll_rate}
        inputs.update(rear_wheel_rate=rear_wheel_rate, steer_rate=steer_rate)
        inputs.update(steer_torque=steer_torque, rear_wheel_torque=rear_wheel_torque)
        for name, value in inputs.items():
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                raise StateError(name, value, "a finite number")
        data = self.create_data()
        pitch = self.solve_pitch(data, yaw, roll, steer)
        moore_q = np.array([0.0, 0.0, yaw, roll, pitch, 0.0, steer, 0.0])
        moore_u = self.dependent_rates(data, moore_q, np.array([roll_rate, rear_wheel_rate, steer_rate]))
        u_dot = self.moore_accelerations(data, moore_q, moore_u, steer_torque, rear_wheel_torque)
        return moore_q, moore_u, u_dot


def load_whipple(source: WhippleParameters | str | Path | None = None) -> WhippleModel:
    """Load the Whipple bicycle through the rolling engine.

    Args:
        source: Parameters (default: the benchmark), or a URDF (text or path)
            written by :func:`~wip_pin.bicycle.urdf.build_whipple_urdf`.

    Returns:
        The model; its gravity is the parameters' g (9.81 m/s^2 for a URDF).

    Raises:
        UrdfError: A URDF that is not such a bicycle.
    """
    if source is None:
        source = WhippleParameters.benchmark()
    if isinstance(source, WhippleParameters):
        params, urdf = source, build_whipple_urdf(source)
    else:
        if isinstance(source, str) and "<robot" not in source:
            source = Path(source)
        params = read_whipple_parameters(source)
        urdf = read_urdf_text(source) if isinstance(source, Path) else source
    rolling = load_rolling_model(urdf, wheels="auto", root="free-flyer", gravity=params.g)
    model = rolling.model

    def joint(name: str) -> tuple[int, int]:
        j = model.joints[model.getJointId(name)]
        return j.idx_q, j.idx_v

    (rear_q, rear_v), (steer_q, steer_v), (front_q, front_v) = (
        joint(REAR_WHEEL_JOINT),
        joint(STEER_JOINT),
        joint(FRONT_WHEEL_JOINT),
    )
    layout = MooreLayout(params.lam, params.r_R, rear_q, rear_v, steer_q, steer_v, front_q, front_v, model.nq)
    return WhippleModel(params, urdf, rolling, layout)
