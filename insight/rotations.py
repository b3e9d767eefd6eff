"""The one rotation module: ingest, robots, the policy runner and the sim.

rpy = extrinsic x-y-z roll/pitch/yaw, R = Rz(yaw) @ Ry(pitch) @ Rx(roll): the convention of
`robots.base` and of the xArm controller. The matrix/rpy/rotvec functions take one rotation or a
batch (leading axes), so ingest converts whole recordings and a controller one pose with the same
code. Quaternions are (w, x, y, z), MuJoCo's order, everywhere here except where a recording says
otherwise: `quat_to_matrix(q, order)` takes the order explicitly. The `quat_*` helpers below it
work on one quaternion through MuJoCo's own routines: the sim's per-step path, kept exactly as
its datasets and checkpoints were made.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike


def _skew(k: np.ndarray) -> np.ndarray:
    z = np.zeros(k.shape[:-1])
    return np.stack(
        [
            np.stack([z, -k[..., 2], k[..., 1]], -1),
            np.stack([k[..., 2], z, -k[..., 0]], -1),
            np.stack([-k[..., 1], k[..., 0], z], -1),
        ],
        -2,
    )


def rpy_to_matrix(rpy: np.ndarray) -> np.ndarray:
    """(..., 3) roll, pitch, yaw -> (..., 3, 3)."""
    rpy = np.asarray(rpy, dtype=np.float64)
    r, p, y = rpy[..., 0], rpy[..., 1], rpy[..., 2]
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.stack(
        [
            np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], -1),
            np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], -1),
            np.stack([-sp, cp * sr, cp * cr], -1),
        ],
        -2,
    )


def matrix_to_rpy(m: np.ndarray) -> np.ndarray:
    """(..., 3, 3) -> (..., 3); at gimbal lock (pitch +-90 deg) roll is folded into yaw."""
    m = np.asarray(m, dtype=np.float64)
    pitch = np.arcsin(np.clip(-m[..., 2, 0], -1.0, 1.0))
    locked = np.abs(m[..., 2, 0]) >= 1.0 - 1e-9
    roll = np.where(locked, 0.0, np.arctan2(m[..., 2, 1], m[..., 2, 2]))
    yaw = np.where(
        locked, np.arctan2(-m[..., 0, 1], m[..., 1, 1]), np.arctan2(m[..., 1, 0], m[..., 0, 0])
    )
    return np.stack([roll, pitch, yaw], -1)


def quat_to_matrix(q: np.ndarray, order: str) -> np.ndarray:
    """(..., 4) quaternion (normalized here), component order xyzw or wxyz -> (..., 3, 3)."""
    q = np.asarray(q, dtype=np.float64)
    if order == "wxyz":
        q = q[..., [1, 2, 3, 0]]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def rotvec_to_matrix(v: np.ndarray) -> np.ndarray:
    """(..., 3) axis * angle -> (..., 3, 3) (Rodrigues)."""
    v = np.asarray(v, dtype=np.float64)
    angle = np.linalg.norm(v, axis=-1)
    k = _skew(v / np.where(angle > 1e-12, angle, 1.0)[..., None])
    s, c = np.sin(angle)[..., None, None], np.cos(angle)[..., None, None]
    return np.eye(3) + s * k + (1 - c) * (k @ k)


def matrix_to_rotvec(m: np.ndarray) -> np.ndarray:
    """(..., 3, 3) -> (..., 3) axis * angle, stable near 0 and near 180 deg."""
    m = np.asarray(m, dtype=np.float64)
    angle = np.arccos(np.clip((np.trace(m, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0))
    w = np.stack(
        [m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], -1
    )
    sin = np.sin(angle)
    general = (
        w * np.where(sin > 1e-8, angle / (2.0 * np.where(sin > 1e-8, sin, 1.0)), 0.5)[..., None]
    )
    # near 180 deg the antisymmetric part vanishes: the axis comes from the symmetric part
    axis = np.sqrt(np.clip((np.diagonal(m, axis1=-2, axis2=-1) + 1.0) / 2.0, 0.0, None))
    i = np.argmax(axis, axis=-1)[..., None]
    row = np.take_along_axis(m, i[..., None], axis=-2)[..., 0, :]
    col = np.take_along_axis(m, i[..., None], axis=-1)[..., 0]
    signs = np.sign(row + col)
    np.put_along_axis(signs, i, 1.0, axis=-1)
    flipped = angle[..., None] * axis * signs
    return np.where((angle > np.pi - 1e-6)[..., None], flipped, general)


def local_delta(rpy_from: np.ndarray, rpy_to: np.ndarray) -> np.ndarray:
    """The gripper-local rotation vector taking orientation `rpy_from` to `rpy_to`."""
    return matrix_to_rotvec(np.swapaxes(rpy_to_matrix(rpy_from), -1, -2) @ rpy_to_matrix(rpy_to))


def apply_local_delta(rpy: np.ndarray, delta_rotvec: np.ndarray) -> np.ndarray:
    """Orientation after rotating by `delta_rotvec` expressed in the gripper (local) frame."""
    return matrix_to_rpy(rpy_to_matrix(rpy) @ rotvec_to_matrix(delta_rotvec))


# ------------------------------------------- one (w, x, y, z) quaternion at a time, via MuJoCo
def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    import mujoco  # measured: 0.4 s of `insight --help`, which loads this module through ingest

    out = np.zeros(4)
    mujoco.mju_mulQuat(out, np.asarray(a, float), np.asarray(b, float))
    return out


def quat_from_rotvec(v: ArrayLike) -> np.ndarray:
    import mujoco  # start-up cost: see quat_mul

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
    import mujoco  # start-up cost: see quat_mul

    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(q, float))
    return m.reshape(3, 3)


def mat_to_quat(m: np.ndarray) -> np.ndarray:
    import mujoco  # start-up cost: see quat_mul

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
