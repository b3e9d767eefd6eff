"""Rotation helpers (numpy only): extrinsic-xyz roll/pitch/yaw and rotation vectors.

R = Rz(yaw) @ Ry(pitch) @ Rx(roll), the convention of `robots.base` and of the xArm controller.
"""

from __future__ import annotations

import numpy as np


def rpy_to_matrix(rpy: np.ndarray) -> np.ndarray:
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def matrix_to_rpy(m: np.ndarray) -> np.ndarray:
    pitch = np.arcsin(np.clip(-m[2, 0], -1.0, 1.0))
    if abs(m[2, 0]) < 1.0 - 1e-9:
        return np.array([np.arctan2(m[2, 1], m[2, 2]), pitch, np.arctan2(m[1, 0], m[0, 0])])
    return np.array([0.0, pitch, np.arctan2(-m[0, 1], m[1, 1])])  # gimbal lock: fold roll into yaw


def rotvec_to_matrix(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    angle = float(np.linalg.norm(v))
    if angle < 1e-12:
        return np.eye(3)
    k = v / angle
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx


def matrix_to_rotvec(m: np.ndarray) -> np.ndarray:
    cos = np.clip((np.trace(m) - 1.0) / 2.0, -1.0, 1.0)
    angle = float(np.arccos(cos))
    if angle < 1e-9:
        return np.zeros(3)
    if angle > np.pi - 1e-6:  # near 180 degrees: axis from the symmetric part
        axis = np.sqrt(np.clip((np.diag(m) + 1.0) / 2.0, 0.0, None))
        i = int(np.argmax(axis))
        signs = np.sign(m[i] + m[:, i])
        signs[i] = 1.0
        return angle * axis * signs
    w = np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])
    return angle * w / (2.0 * np.sin(angle))


def apply_local_delta(rpy: np.ndarray, delta_rotvec: np.ndarray) -> np.ndarray:
    """Orientation after rotating by `delta_rotvec` expressed in the gripper (local) frame."""
    return matrix_to_rpy(rpy_to_matrix(rpy) @ rotvec_to_matrix(delta_rotvec))


def local_delta(rpy_from: np.ndarray, rpy_to: np.ndarray) -> np.ndarray:
    """The gripper-local rotation vector taking orientation `rpy_from` to `rpy_to`."""
    return matrix_to_rotvec(rpy_to_matrix(rpy_from).T @ rpy_to_matrix(rpy_to))
