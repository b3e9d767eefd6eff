"""Single-axis controller that executes a primitive gap from a VLM proposal.

Translation axes move in the base frame, rotation axes in the gripper-local frame (the
action convention of `insight.robots.base`). The proposal's target is clamped to the
workspace box before any motion (and logged); the environment clips every step again.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel

from insight.acquisition.episode import PrimitiveEpisode
from insight.robots.base import Observation, RobotEnv
from insight.robots.safety import SafetyLimits
from insight.schemas import AXES, GapProposal

log = logging.getLogger(__name__)
HOLDING_STATE = (
    0.1  # gripper state (0 open, 1 fingers touching) above which the fingers hold something
)


@dataclass(frozen=True)
class ControllerConfig:
    step_m: float = 0.01  # translation per control step (0.2 m/s at 20 Hz)
    step_rad: float = 0.08  # rotation per control step (~92 deg/s at 20 Hz)
    settle_steps: int = 3  # hold still after the motion so the scene comes to rest


class GapOutcome(BaseModel):
    label: str
    axis: str
    requested: float  # SI magnitude the VLM asked for
    executed: float  # SI magnitude actually commanded after clamping
    clamped: bool
    ended_by: str  # "magnitude" | "completion_check" | "already_complete"
    steps: int


def clamp_to_box(
    proposal: GapProposal, position: np.ndarray, limits: SafetyLimits | None
) -> tuple[float, bool]:
    """Clamp a translation magnitude so the end effector stays in the workspace box."""
    mag = proposal.magnitude
    if proposal.is_rotation or limits is None:
        return mag, False
    i = AXES.index(proposal.axis)
    target = float(position[i]) + mag
    lo, hi = limits.box_min[i], limits.box_max[i]
    clamped_target = min(max(target, lo), hi)
    if clamped_target != target:
        log.warning(
            "gap %s: proposal %+.3f m on %s leaves the workspace box [%.3f, %.3f]; "
            "clamped to %+.3f m",
            proposal.axis,
            mag,
            proposal.axis,
            lo,
            hi,
            clamped_target - float(position[i]),
        )
        return clamped_target - float(position[i]), True
    return mag, False


def execute_gap(
    env: RobotEnv,
    label: str,
    proposal: GapProposal,
    obs: Observation,
    *,
    limits: SafetyLimits | None,
    config: ControllerConfig = ControllerConfig(),
    completion_check: Callable[[Observation], bool] | None = None,
) -> tuple[PrimitiveEpisode, GapOutcome, Observation]:
    """Drive one axis by the proposed signed magnitude; stop early when the check fires.

    The gripper holds the command in force (`env.gripper_command`). Before any command, any
    finger closure reads as holding: fingers stopped on an object read partly closed (a 4 cm
    block ~0.5), so a "closed past half-way" guess would drop what is held.
    """
    episode = PrimitiveEpisode(label=label)
    mag, clamped = clamp_to_box(proposal, obs.state[:3], limits)
    if proposal.already_complete:
        return (
            episode,
            GapOutcome(
                label=label,
                axis=proposal.axis,
                requested=proposal.magnitude,
                executed=0.0,
                clamped=clamped,
                ended_by="already_complete",
                steps=0,
            ),
            obs,
        )
    per_step = config.step_rad if proposal.is_rotation else config.step_m
    if limits is not None:  # never ask for more per step than the speed cap lets through
        cap = limits.max_rot_speed_rad_s if proposal.is_rotation else limits.max_speed_m_s
        per_step = min(per_step, 0.999 * cap / env.control_hz)
    n = max(1, math.ceil(abs(mag) / per_step - 1e-9))
    delta = mag / n
    gripper_cmd = env.gripper_command
    if gripper_cmd is None:
        gripper_cmd = 1.0 if obs.state[6] > HOLDING_STATE else 0.0
    i = AXES.index(proposal.axis)
    ended_by, done = "magnitude", 0.0
    for _ in range(n):
        action = np.zeros(7, dtype=np.float32)
        action[i] = delta
        action[6] = gripper_cmd
        episode.add(obs, action)
        obs = env.step(action).observation
        done += delta
        if completion_check is not None and completion_check(obs):
            ended_by = "completion_check"
            break
    for _ in range(config.settle_steps):
        hold = np.zeros(7, dtype=np.float32)
        hold[6] = gripper_cmd
        obs = env.step(hold).observation
    return (
        episode,
        GapOutcome(
            label=label,
            axis=proposal.axis,
            requested=proposal.magnitude,
            executed=done,
            clamped=clamped,
            ended_by=ended_by,
            steps=len(episode),
        ),
        obs,
    )
