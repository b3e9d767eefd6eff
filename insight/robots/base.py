"""The environment interface every robot backend implements.

Everything above this module (policy runner, acquisition executor, flywheel) talks only to
`RobotEnv`; switching `robot.type` from `sim` to `xarm` must change nothing else.

Conventions (all backends):
- state vector (`Observation.state`, 7 floats): x, y, z [m, base frame], roll, pitch, yaw
  [rad, extrinsic xyz], gripper opening in [0, 1] (0 = open, 1 = closed).
- action vector (7 floats): dx, dy, dz [m per control step, base frame], drx, dry, drz
  [rad per control step, gripper-local frame], gripper command in [0, 1] (absolute, 1 = close).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from insight.robots.safety import SafetyLimits
from insight.schemas import GapMotion, TaskSpec

STATE_NAMES = ("x", "y", "z", "roll", "pitch", "yaw", "gripper")
ACTION_NAMES = ("dx", "dy", "dz", "drx", "dry", "drz", "gripper_cmd")
CAMERAS = ("scene", "wrist")


class HomeBlocked(RuntimeError):
    """Going home, the straight rise did not reach the home height: something holds the hand
    (fingers hooked under a drawer bar). The robot stops there instead of travelling sideways
    low, which drags whatever it is caught on; a person (or a sim reset) must free it."""


@dataclass
class Observation:
    """What a policy may see. Privileged simulator state is never stored here."""

    state: np.ndarray  # (7,) float32, see module docstring
    images: dict[str, np.ndarray]  # camera name -> HxWx3 uint8
    time_s: float = 0.0


@dataclass
class StepResult:
    observation: Observation
    clipped: bool = False  # the safety layer changed the command
    info: dict = field(default_factory=dict)


@runtime_checkable
class RobotEnv(Protocol):
    """A robot (simulated or real) controlled with end-effector deltas at a fixed rate."""

    control_hz: float
    limits: SafetyLimits  # workspace box + speed caps every command is clipped to

    @property
    def gripper_command(self) -> float | None:
        """The gripper command in force (the last one sent; None before any).

        Not the same as the state's finger reading: fingers stopped on a held block read about
        half closed, and whoever continues the motion must keep sending the command, not the
        reading.
        """
        ...

    def reset(self, seed: int | None = None) -> Observation: ...

    def step(self, action: np.ndarray) -> StepResult: ...

    def observe(self) -> Observation: ...

    def home(self, release: bool = True) -> Observation:
        """Move to the canonical home pose and return the observation there.

        Release (unless `release=False`: the gripper keeps its command, holding what it took),
        rise straight up, then return; raises `HomeBlocked` if the rise is held back."""
        ...

    def close(self) -> None: ...


@runtime_checkable
class GroundingSource(Protocol):
    """Privileged task knowledge a simulated robot exposes to the offline `sim` VLM backend.

    Never handed to a policy. Real robots do not implement it.
    """

    def task_spec(self) -> TaskSpec: ...

    def is_success(self) -> bool: ...

    def is_primitive_done(self, label: str) -> bool: ...

    def gap_motion(self, label: str) -> GapMotion: ...

    def success_margin(self) -> float:
        """Signed distance of the state from the success threshold (perceptual units; +-inf
        where the predicate has no continuous quantity): how borderline the outcome is."""
        ...

    def primitive_margin(self, label: str) -> float:
        """The same for a primitive's done predicate."""
        ...


def world_of(env: object) -> GroundingSource | None:
    """The privileged world behind a robot: a sim robot itself; the xArm SDK twin's simulated scene
    (`env.twin_world`: the offline VLM reads it, and trials record its truth beside the oracle's
    verdict to measure the oracle, never as the score); None on a real robot."""
    if isinstance(env, GroundingSource):
        return env
    world = getattr(env, "twin_world", None)
    return world if isinstance(world, GroundingSource) else None
