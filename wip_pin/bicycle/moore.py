r"""Moore's coordinates of the Whipple bicycle and Pinocchio's (q, v) of its URDF, both ways.

Moore (2012, PhD thesis, ch. 2; sympy's ``test_kane3``, PyDy, dynamicisttoolkit)
uses a Newtonian frame N with x forward, y right, z down. q1, q2: the rear
contact point's x and y in N; q3 yaw about n3, q4 roll about the yawed x
axis, q5 pitch about the rolled y axis, so that the rear frame C is
Rz(q3) Rx(q4) Ry(q5) (body-fixed z-x-y) and its c3 axis is the steer axis
pointing down (upright, q5 = lambda); q6 the rear wheel's angle about c2;
q7 the steer angle about c3; q8 the front wheel's angle about the fork's y
axis. u = q_dot. Roll and steer are the benchmark's phi and delta.

The URDF (:mod:`wip_pin.bicycle.urdf`) is z up: its world W is N turned by
pi about x (D = diag(1, -1, -1)), and its rear frame link L is Moore's C
turned back by lambda about c2 and by pi about x: R_WL = D Rz Rx Ry(q5 -
lambda) D. Its joints turn about +y (left) and the steer axis pointing up,
so the joint angles are -q6, -q7 and -q8. Pinocchio's free-flyer velocity is
the rear frame's body twist (linear velocity of the link origin, angular
velocity, both in L), and its v_dot the time derivative of those components.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

#: Turns N (z down, y right) into the URDF world W (z up, y left), and back.
FLIP = np.diag([1.0, -1.0, -1.0])

E1, E2, E3 = np.eye(3)


def rotation_x(angle: float) -> np.ndarray:
    """Rotation by ``angle`` [rad] about x."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_y(angle: float) -> np.ndarray:
    """Rotation by ``angle`` [rad] about y."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rotation_z(angle: float) -> np.ndarray:
    """Rotation by ``angle`` [rad] about z."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class MooreLayout:
    """Where the bicycle's joints sit in Pinocchio's q and v, and the geometry the map needs.

    Attributes:
        lam: Steer axis tilt lambda [rad].
        r_R: Rear wheel radius [m] (the rear frame link's origin is r_R below the rear hub).
        rear_q: Index in q of the rear wheel joint's (cos, sin).
        rear_v: Index in v of the rear wheel joint.
        steer_q: Index in q of the steer angle.
        steer_v: Index in v of the steer joint.
        front_q: Index in q of the front wheel joint's (cos, sin).
        front_v: Index in v of the front wheel joint.
        nq: Size of q (12: free-flyer 7, two continuous wheels 2 each, steer 1).
    """

    lam: float
    r_R: float
    rear_q: int
    rear_v: int
    steer_q: int
    steer_v: int
    front_q: int
    front_v: int
    nq: int = 12

    def _frames(self, yaw: float, roll: float, pitch: float):
        yawed = rotation_z(yaw)
        rolled = yawed @ rotation_x(roll)
        rear_N = rolled @ rotation_y(pitch - self.lam)
        return yawed, rolled, FLIP @ rear_N @ FLIP

    def configuration(self, moore_q: np.ndarray) -> np.ndarray:
        """Pinocchio's q (nq,) of Moore's q1..q8."""
        q1, q2, q3, q4, q5, q6, q7, q8 = (float(x) for x in moore_q)
        _, rolled, R_WL = self._frames(q3, q4, q5)
        hub_N = np.array([q1, q2, 0.0]) - self.r_R * rolled[:, 2]
        origin_W = FLIP @ hub_N - R_WL @ np.array([0.0, 0.0, self.r_R])
        q = np.zeros(self.nq)
        q[:7] = pin.SE3ToXYZQUAT(pin.SE3(R_WL, origin_W))
        q[self.rear_q : self.rear_q + 2] = (math.cos(-q6), math.sin(-q6))
        q[self.steer_q] = -q7
        q[self.front_q : self.front_q + 2] = (math.cos(-q8), math.sin(-q8))
        return q

    def _euler_rate_matrix(self, yawed: np.ndarray, rolled: np.ndarray) -> np.ndarray:
        # omega_N = u3 n3 + u4 a1 + u5 b2 (yaw about n3, roll about the yawed x, pitch about the rolled y).
        return np.column_stack([E3, yawed[:, 0], rolled[:, 1]])

    def velocity(self, moore_q: np.ndarray, moore_u: np.ndarray) -> np.ndarray:
        """Pinocchio's v (nv = 9) of Moore's (q, u) (linear in u)."""
        q3, q4, q5 = (float(x) for x in moore_q[2:5])
        u = np.asarray(moore_u, dtype=float)
        yawed, rolled, R_WL = self._frames(q3, q4, q5)
        omega_N = self._euler_rate_matrix(yawed, rolled) @ u[2:5]
        omega_roll_N = u[2] * E3 + u[3] * yawed[:, 0]
        hub_rate_N = np.array([u[0], u[1], 0.0]) - self.r_R * np.cross(omega_roll_N, rolled[:, 2])
        omega_W = FLIP @ omega_N
        origin_rate_W = FLIP @ hub_rate_N - np.cross(omega_W, R_WL @ np.array([0.0, 0.0, self.r_R]))
        v = np.zeros(9)
        v[:3] = R_WL.T @ origin_rate_W
        v[3:6] = R_WL.T @ omega_W
        v[self.rear_v], v[self.steer_v], v[self.front_v] = -u[5], -u[6], -u[7]
        return v

    def velocity_matrix(self, moore_q: np.ndarray) -> np.ndarray:
        """B (9 x 8) with v = B u at Moore's q."""
        return np.column_stack([self.velocity(moore_q, e) for e in np.eye(8)])

    def coordinates(self, q: np.ndarray) -> np.ndarray:
        """Moore's q1..q8 of Pinocchio's q (wheel angles in (-pi, pi], roll in [-pi/2, pi/2])."""
        placement = pin.XYZQUATToSE3(np.asarray(q[:7], dtype=float))
        R_WL = placement.rotation
        R_N = FLIP @ R_WL @ FLIP
        roll = math.atan2(R_N[2, 1], math.hypot(R_N[2, 0], R_N[2, 2]))
        pitch = math.atan2(-R_N[2, 0], R_N[2, 2]) + self.lam
        yaw = math.atan2(-R_N[0, 1], R_N[1, 1])
        _, rolled, _ = self._frames(yaw, roll, pitch)
        hub_W = placement.translation + R_WL @ np.array([0.0, 0.0, self.r_R])
        contact_N = FLIP @ hub_W + self.r_R * rolled[:, 2]
        rear = math.atan2(q[self.rear_q + 1], q[self.rear_q])
        front = math.atan2(q[self.front_q + 1], q[self.front_q])
        return np.array([contact_N[0], contact_N[1], yaw, roll, pitch, -rear, -float(q[self.steer_q]), -front])

    def rates(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Moore's u1..u8 of Pinocchio's (q, v) (v with the rear contact on the ground)."""
        moore_q = self.coordinates(q)
        yawed, rolled, R_WL = self._frames(*moore_q[2:5])
        omega_W = R_WL @ v[3:6]
        u345 = np.linalg.solve(self._euler_rate_matrix(yawed, rolled), FLIP @ omega_W)
        hub_rate_W = R_WL @ v[:3] + np.cross(omega_W, R_WL @ np.array([0.0, 0.0, self.r_R]))
        omega_roll_N = u345[0] * E3 + u345[1] * yawed[:, 0]
        contact_rate_N = FLIP @ hub_rate_W + self.r_R * np.cross(omega_roll_N, rolled[:, 2])
        return np.array(
            [contact_rate_N[0], contact_rate_N[1], *u345, -v[self.rear_v], -v[self.steer_v], -v[self.front_v]]
        )

    def accelerations(self, q: np.ndarray, v: np.ndarray, v_dot: np.ndarray) -> np.ndarray:
        """Moore's u1_dot..u8_dot of Pinocchio's (q, v, v_dot), second-order kinematics exactly."""
        moore_q = self.coordinates(q)
        u = self.rates(q, v)
        yawed, rolled, R_WL = self._frames(*moore_q[2:5])
        a1, b2, b3 = yawed[:, 0], rolled[:, 1], rolled[:, 2]
        omega_L, linear_L = v[3:6], v[:3]
        omega_W = R_WL @ omega_L
        omega_dot_N = FLIP @ (R_WL @ v_dot[3:6])
        omega_roll_N = u[2] * E3 + u[3] * a1
        a1_dot = np.cross(u[2] * E3, a1)
        b2_dot = np.cross(omega_roll_N, b2)
        # omega_N = E u345 => omega_dot_N = E u345_dot + E_dot u345.
        E_dot_u = u[3] * a1_dot + u[4] * b2_dot
        u345_dot = np.linalg.solve(self._euler_rate_matrix(yawed, rolled), omega_dot_N - E_dot_u)
        arm_W = R_WL @ np.array([0.0, 0.0, self.r_R])
        origin_acc_W = R_WL @ (v_dot[:3] + np.cross(omega_L, linear_L))
        omega_dot_W = R_WL @ v_dot[3:6]
        hub_acc_W = origin_acc_W + np.cross(omega_dot_W, arm_W) + np.cross(omega_W, np.cross(omega_W, arm_W))
        omega_roll_dot_N = u345_dot[0] * E3 + u345_dot[1] * a1 + u[3] * a1_dot
        contact_acc_N = FLIP @ hub_acc_W + self.r_R * (
            np.cross(omega_roll_dot_N, b3) + np.cross(omega_roll_N, np.cross(omega_roll_N, b3))
        )
        return np.array(
            [
                contact_acc_N[0],
                contact_acc_N[1],
                *u345_dot,
                -v_dot[self.rear_v],
                -v_dot[self.steer_v],
                -v_dot[self.front_v],
            ]
        )


def roll_torque_force(layout: MooreLayout, q: np.ndarray, roll_torque: float) -> np.ndarray:
    """Generalized force (9,) of a couple ``roll_torque`` [N m] on the rear frame about the roll axis.

    The couple is along the yawed x axis a1 (n3 x a1 ... Moore's roll axis), so
    its power is roll_torque * u4: it is the force conjugate to the roll angle
    q4, the benchmark's roll torque T_phi.
    """
    moore_q = layout.coordinates(q)
    yawed = rotation_z(float(moore_q[2]))
    R_WL = pin.XYZQUATToSE3(np.asarray(q[:7], dtype=float)).rotation
    tau = np.zeros(9)
    tau[3:6] = R_WL.T @ (FLIP @ (roll_torque * yawed[:, 0]))
    return tau
