"""Differential IK for the arm: damped least squares on the TCP site Jacobian (`mj_jacSite`).

One `step` turns a TCP pose error into joint position targets: damped pseudo-inverses
(J^T (J J^T + lambda^2 I)^-1) of the position rows, then of the rotation rows in their null space,
plus a pull towards a rest posture in what is left (the 7th DoF: elbow up, away from the
joint limits), and the result clipped inside the joint limits less a margin. Position servos then
track the targets; the caller runs it every few physics substeps.
"""

from __future__ import annotations

import mujoco
import numpy as np

from insight import rotations

DAMPING = 0.03  # lambda: bounds dq near singularities (m / rad of error per unit of dq)
NULL_GAIN = 0.05  # fraction of the posture error removed per call, in the null space only
LIMIT_MARGIN = 0.02  # rad kept clear of every joint limit
MAX_DQ = 0.25  # rad per call: a wild error (tracking lost) never yanks a joint


class DiffIK:
    def __init__(
        self, model: mujoco.MjModel, site: str, joints: tuple[str, ...], rest_q: np.ndarray
    ) -> None:
        self.model = model
        self.site = model.site(site).id
        self.qadr = np.array([model.joint(j).qposadr[0] for j in joints])
        self.dofs = np.array([model.joint(j).dofadr[0] for j in joints])
        rng = np.array([model.joint(j).range for j in joints], float)
        self.lo, self.hi = rng[:, 0] + LIMIT_MARGIN, rng[:, 1] - LIMIT_MARGIN
        self.rest_q = np.clip(np.asarray(rest_q, float), self.lo, self.hi)
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))

    def error(self, data: mujoco.MjData, pos: np.ndarray, quat: np.ndarray) -> np.ndarray:
        """(6,) world-frame error from the site's pose to (pos, quat): translation, rotvec."""
        cur = np.zeros(4)
        mujoco.mju_mat2Quat(cur, data.site_xmat[self.site])
        rot = rotations.rotvec_from_quat(
            rotations.quat_mul(np.asarray(quat, float), rotations.quat_conj(cur))
        )
        return np.concatenate([np.asarray(pos, float) - data.site_xpos[self.site], rot])

    def step(
        self,
        data: mujoco.MjData,
        pos: np.ndarray,
        quat: np.ndarray,
        rest_q: np.ndarray | None = None,
        null_gain: float = NULL_GAIN,
    ) -> np.ndarray:
        """Joint targets that move the site by the whole error (first order), within the limits.

        Position comes first, orientation in what the position task leaves free, the posture in
        what both leave: a pose the arm cannot take keeps the tcp where it was told and gives up
        orientation, rather than the hand wandering off. A joint at a limit that the solution
        pushes further is locked and the rest re-solved."""
        mujoco.mj_jacSite(self.model, data, self._jacp, self._jacr, self.site)
        jp, jr = self._jacp[:, self.dofs], self._jacr[:, self.dofs]
        q = data.qpos[self.qadr]
        e = self.error(data, pos, quat)
        rest = self.rest_q if rest_q is None else rest_q
        free = np.ones(len(q), bool)
        for _ in range(3):
            dq = _prioritized(jp * free, jr * free, e, null_gain * (rest - q) * free)
            pushed = ((q + dq <= self.lo) & (dq < 0)) | ((q + dq >= self.hi) & (dq > 0))
            if not np.any(pushed & free):
                break
            free &= ~pushed
        n = float(np.max(np.abs(dq)))
        if n > MAX_DQ:
            dq *= MAX_DQ / n
        return np.clip(q + dq, self.lo, self.hi)

    def solve(
        self,
        data: mujoco.MjData,
        pos: np.ndarray,
        quat: np.ndarray,
        seed: np.ndarray,
        iters: int = 300,
        tol: float = 1e-5,
    ) -> np.ndarray:
        """Joint positions putting the site at (pos, quat) near the posture `seed`, iterated
        kinematically on `data` (a scratch copy: its qpos is overwritten). For resets only: the
        first half of the iterations pulls towards `seed` in the null space, the rest converges."""
        seed = np.clip(np.asarray(seed, float), self.lo, self.hi)
        data.qpos[self.qadr] = seed
        for i in range(iters):
            mujoco.mj_kinematics(self.model, data)
            mujoco.mj_comPos(self.model, data)
            if i >= iters // 2 and np.linalg.norm(self.error(data, pos, quat)) < tol:
                break
            gain = 0.5 if i < iters // 2 else 0.0
            data.qpos[self.qadr] = self.step(data, pos, quat, rest_q=seed, null_gain=gain)
        return data.qpos[self.qadr].copy()


def _dls(a: np.ndarray) -> np.ndarray:
    """Damped pseudo-inverse of a (k, n) matrix."""
    return a.T @ np.linalg.inv(a @ a.T + DAMPING**2 * np.eye(a.shape[0]))


def _prioritized(jp: np.ndarray, jr: np.ndarray, e: np.ndarray, posture: np.ndarray) -> np.ndarray:
    eye = np.eye(jp.shape[1])
    pp = _dls(jp)
    dq = pp @ e[:3]
    n1 = eye - pp @ jp
    jr1 = jr @ n1
    pr = _dls(jr1)
    dq = dq + n1 @ (pr @ (e[3:] - jr @ dq))
    n2 = n1 @ (eye - pr @ jr1)
    return dq + n2 @ posture
