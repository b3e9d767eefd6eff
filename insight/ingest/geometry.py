"""Rotation conversions (numpy only): rpy = extrinsic xyz, quaternions xyzw or wxyz."""

from __future__ import annotations

import numpy as np


def rpy_to_matrix(rpy: np.ndarray) -> np.ndarray:
    """(N,3) roll, pitch, yaw (extrinsic x, y, z) -> (N,3,3); R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = (np.asarray(rpy, dtype=np.float64)[:, i] for i in range(3))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.stack([
        np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], -1),
        np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], -1),
        np.stack([-sp, cp * sr, cp * cr], -1),
    ], -2)


def matrix_to_rpy(m: np.ndarray) -> np.ndarray:
    pitch = np.arcsin(np.clip(-m[:, 2, 0], -1.0, 1.0))
    roll = np.arctan2(m[:, 2, 1], m[:, 2, 2])
    yaw = np.arctan2(m[:, 1, 0], m[:, 0, 0])
    return np.stack([roll, pitch, yaw], -1)


def quat_to_matrix(q: np.ndarray, order: str = "xyzw") -> np.ndarray:
    q = np.asarray(q, dtype=np.float64)
    if order == "wxyz":
        q = q[:, [1, 2, 3, 0]]
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    x, y, z, w = (q[:, i] for i in range(4))
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def matrix_to_rotvec(m: np.ndarray) -> np.ndarray:
    """(N,3,3) -> (N,3) axis * angle; stable near 0, adequate for per-step deltas (< pi)."""
    cos = np.clip((np.trace(m, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos)
    axis = np.stack([m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1]], -1)
    sin = np.sin(angle)
    scale = np.where(sin > 1e-8, angle / (2.0 * np.where(sin > 1e-8, sin, 1.0)), 0.5)
    return axis * scale[:, None]


def relative_rotvec(rpy_from: np.ndarray, rpy_to: np.ndarray) -> np.ndarray:
    """Rotation taking `from` to `to`, expressed in the `from` (gripper-local) frame, as a rotvec."""
    a, b = rpy_to_matrix(rpy_from), rpy_to_matrix(rpy_to)
    return matrix_to_rotvec(np.einsum("nji,njk->nik", a, b))
