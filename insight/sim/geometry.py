"""Small rotation helpers (wxyz quaternions, MuJoCo's convention) so the sim needs no scipy."""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import ArrayLike


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros(4)
    mujoco.mju_mulQuat(out, np.asarray(a, float), np.asarray(b, float))
    return out


def quat_from_rotvec(v: ArrayLike) -> np.ndarray:
    v = np.asarray(v, float)
    angle = float(np.linalg.norm(v))
    out = np.array([1.0, 0.0, 0.0, 0.0])
    if angle > 1e-12:
        mujoco.mju_axisAngle2Quat(out, v / angle, angle)
    return out


def rotvec_from_quat(q: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, angle in [0, pi]) of a unit quaternion."""
    q = np.asarray(q, float)
    q = q / np.linalg.norm(q)
    if q[0] < 0:
        q = -q
    s = float(np.linalg.norm(q[1:]))
    if s < 1e-12:
        return np.zeros(3)
    return q[1:] / s * (2.0 * math.atan2(s, q[0]))


def quat_conj(q: np.ndarray) -> np.ndarray:
    return np.array([q[0], -q[1], -q[2], -q[3]], float)


def quat_to_mat(q: np.ndarray) -> np.ndarray:
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(q, float))
    return m.reshape(3, 3)


def mat_to_quat(m: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(m, float).reshape(9))
    return q


def euler_xyz(q: np.ndarray) -> np.ndarray:
    """Extrinsic x-y-z angles (R = Rz(yaw) Ry(pitch) Rx(roll)).

    Roll is reported in [-pi/2, 3*pi/2) rather than (-pi, pi]: a gripper pointing down has
    roll = pi, and the usual range would make that wrap at every tremor of the hand.
    """
    r = quat_to_mat(q)
    pitch = -math.asin(max(-1.0, min(1.0, r[2, 0])))
    roll = math.atan2(r[2, 1], r[2, 2])
    yaw = math.atan2(r[1, 0], r[0, 0])
    if roll < -math.pi / 2:
        roll += 2 * math.pi
    return np.array([roll, pitch, yaw])


def quat_from_euler_xyz(roll: float, pitch: float, yaw: float) -> np.ndarray:
    qx = quat_from_rotvec([roll, 0, 0])
    qy = quat_from_rotvec([0, pitch, 0])
    qz = quat_from_rotvec([0, 0, yaw])
    return quat_mul(qz, quat_mul(qy, qx))


def wrap_angle(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def look_at_xyaxes(pos: np.ndarray, target: np.ndarray) -> str:
    """MJCF `xyaxes` for a camera at `pos` looking at `target` with world z up."""
    fwd = np.asarray(target, float) - np.asarray(pos, float)
    fwd /= np.linalg.norm(fwd)
    x = np.cross(fwd, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(x, fwd)
    return " ".join(f"{v:.5f}" for v in (*x, *y))
