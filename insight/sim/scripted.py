"""Scripted rollouts: human-like demos of base skills and single-axis oracle solutions.

`run_demo` plays every plan step from its script. `run_oracle` plays the known steps the same
way but executes each gap step as the paper's low-level controller would: one axis, the
ground-truth signed magnitude, nothing else — proof the acquisition task is achievable. A
`HOME_STEP` is the env's own `home()` in both, as in a trial.
Both return the actions and the ground-truth primitive segments (frame ranges per label).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from insight import rotations
from insight.robots.base import Observation
from insight.robots.recorder import GroundTruthSegment
from insight.schemas import HOME_STEP, GapMotion
from insight.sim.env import SimEnv
from insight.sim.tasks.config import split_call
from insight.sim.tasks.scripts import SCRIPTS, Style, Waypoint

OnStep = Callable[[Observation, np.ndarray], None]
WAYPOINT_BUDGET = 80  # steps before a waypoint is abandoned (the rollout then usually fails)


@dataclass
class Rollout:
    actions: list[np.ndarray] = field(default_factory=list)
    segments: list[GroundTruthSegment] = field(default_factory=list)
    success: bool = False

    @property
    def num_frames(self) -> int:
        return len(self.actions)


class _Driver:
    """Issues actions, records them, and keeps the observation the next action is based on."""

    def __init__(self, env: SimEnv, on_step: OnStep | None, rng: np.random.Generator, style: Style):
        self.env, self.on_step, self.rng, self.style = env, on_step, rng, style
        self.obs = env.observe()
        self.rollout = Rollout()

    def act(self, action: np.ndarray) -> None:
        action = np.asarray(action, np.float32)
        if self.on_step is not None:
            self.on_step(self.obs, action)
        self.rollout.actions.append(action)
        self.obs = self.env.step(action).observation

    def follow(self, wp: Waypoint) -> None:
        env, s = self.env, self.style
        vmax = s.speed * env.limits.max_speed_m_s / env.control_hz
        wmax = s.speed * env.limits.max_rot_speed_rad_s / env.control_hz
        for _ in range(WAYPOINT_BUDGET):
            pos, quat = env.tcp_pose()
            dp = wp.pos - pos
            dr = rotations.rotvec_from_quat(rotations.quat_mul(rotations.quat_conj(quat), wp.quat))
            if np.linalg.norm(dp) < wp.tol and np.linalg.norm(dr) < 0.03:
                break
            dp = _cap(0.7 * dp, vmax) + self.rng.normal(0, s.noise_m, 3)
            dr = _cap(0.7 * dr, wmax) + self.rng.normal(0, s.noise_rad, 3)
            self.act(np.concatenate([dp, dr, [wp.grip]]))
        for _ in range(wp.settle):
            self.act(np.concatenate([np.zeros(6), [wp.grip]]))

    def single_axis(self, gap: GapMotion, grip: float) -> None:
        """Constant-speed motion along one axis for the signed magnitude (no feedback)."""
        i = ("dx", "dy", "dz", "drx", "dry", "drz").index(gap.axis)
        cap = self.env.limits.max_rot_speed_rad_s if i >= 3 else self.env.limits.max_speed_m_s
        step = self.style.speed * cap / self.env.control_hz
        remaining = gap.magnitude
        while abs(remaining) > 1e-9:
            d = float(np.clip(remaining, -step, step))
            a = np.zeros(7)
            a[i], a[6] = d, grip
            self.act(a)
            remaining -= d
        for _ in range(4):
            self.act(np.concatenate([np.zeros(6), [grip]]))

    def pause(self) -> None:
        if self.rng.random() < self.style.pause_p:
            for _ in range(int(self.rng.integers(1, 5))):
                self.act(np.concatenate([np.zeros(6), [self._grip()]]))

    def _grip(self) -> float:
        return 1.0 if self.env._finger_goal < 1e-6 else 0.0


def _cap(v: np.ndarray, limit: float) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v * (limit / n) if n > limit else v


def _run(
    env: SimEnv, seed: int, oracle: bool, on_step: OnStep | None, style: Style | None
) -> Rollout:
    rng = np.random.default_rng([seed, 7])
    env.reset(seed)
    drv = _Driver(env, on_step, rng, style or Style.human(rng))
    for step in env.task.plan:
        start = drv.rollout.num_frames
        if (
            step.label == HOME_STEP
        ):  # the robot's homing routine, as in trials, its commands recorded
            env.home(act=drv.act)
        elif step.gap is not None and (oracle or step.script is None):
            drv.single_axis(env.gap_motion(step.label), drv._grip())
        elif step.script is None:
            raise ValueError(
                f"task {env.task.name!r}: step {step.label!r} has no script for a demo"
            )
        else:
            name, params = split_call(step.script, SCRIPTS, "script")
            for wp in SCRIPTS[name](env, rng, drv.style, **params):
                drv.follow(wp)
        drv.pause()
        drv.rollout.segments.append(GroundTruthSegment(step.label, start, drv.rollout.num_frames))
    drv.rollout.success = env.is_success()
    return drv.rollout


def run_demo(
    env: SimEnv, seed: int, on_step: OnStep | None = None, style: Style | None = None
) -> Rollout:
    """A human-like scripted demo of a base skill (every step from its script)."""
    return _run(env, seed, oracle=False, on_step=on_step, style=style)


def run_oracle(
    env: SimEnv, seed: int, on_step: OnStep | None = None, style: Style | None = None
) -> Rollout:
    """Known steps scripted, gap steps as one single-axis motion of the true magnitude."""
    return _run(env, seed, oracle=True, on_step=on_step, style=style)


def run_scripted(
    env: SimEnv, seed: int, on_step: OnStep | None = None, style: Style | None = None
) -> Rollout:
    """Demo for base tasks, oracle for acquisition tasks."""
    return _run(env, seed, oracle=env.task.kind == "acquisition", on_step=on_step, style=style)
