"""Topic-mapping profiles: which MCAP channel gives which dataset feature, and how to read it.

A profile is plain YAML (`ingest/<name>.yaml` on the config search path, or any path), validated
here, so a user can describe a new rig without code; every key is in docs/INGEST.md. Field paths
are dotted with optional indexes or slices: `pose.position`, `position[0]`,
`cartesian_position[3:6]`. An empty path is the whole message.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from insight.config import first_error, load_preset

#: where a sample's time comes from: the MCAP log/publish time, or a stamp field in the message
#: "log_time" | "publish_time" | field path to {sec,nanosec} / {seconds,nanos} / {sec,nsec} / ns int
Stamp = str
LENGTH_TO_M = {"m": 1.0, "cm": 1e-2, "mm": 1e-3}
ANGLE_TO_RAD = {"rad": 1.0, "deg": 3.141592653589793 / 180.0}


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Units(_Spec):
    position: Literal["m", "cm", "mm"] = "m"
    angle: Literal["rad", "deg"] = "rad"


class PoseSpec(_Spec):
    """A pose (and optionally the gripper) read from one channel."""

    topic: str
    position: str
    orientation: str
    orientation_format: Literal["rpy", "quat_xyzw", "quat_wxyz"] = "rpy"
    gripper: str | None = None
    #: raw gripper value when fully open, when fully closed (mapped to 0 and 1)
    gripper_range: tuple[float, float] = (0.0, 1.0)
    units: Units = Units()
    stamp: Stamp | None = None


class GripperSpec(_Spec):
    """The gripper from its own channel (e.g. sensor_msgs/JointState)."""

    topic: str
    field: str
    range: tuple[float, float] = (0.0, 1.0)
    stamp: Stamp | None = None


class CommandSpec(_Spec):
    """A channel that already carries the 7-d action of the contract (deltas per control step)."""

    topic: str
    field: str = ""
    units: Units = Units()
    stamp: Stamp | None = None


class ActionSpec(_Spec):
    """How actions are obtained.

    command: read a 7-d delta action from `command`.
    target_pose: a commanded absolute pose (`target`) turned into a delta from the current state.
    pose_delta: computed from consecutive states (next state - current state).
    """

    source: Literal["command", "target_pose", "pose_delta"]
    command: CommandSpec | None = None
    target: PoseSpec | None = None

    @model_validator(mode="after")
    def _has_channel(self) -> ActionSpec:
        if self.source == "command" and self.command is None:
            raise ValueError("action.source 'command' needs action.command")
        if self.source == "target_pose" and self.target is None:
            raise ValueError("action.source 'target_pose' needs action.target")
        return self


class CameraSpec(_Spec):
    topic: str
    #: compressed: message with a `data` field (JPEG/PNG bytes, base64 in JSON);
    #: raw: sensor_msgs/Image or foxglove RawImage; bytes: the MCAP payload itself is the JPEG
    format: Literal["compressed", "raw", "bytes"] = "compressed"
    stamp: Stamp | None = None


class CamerasSpec(_Spec):
    required: bool = True  # False: state-only recordings are fine (cameras used when present)
    streams: dict[str, CameraSpec] = Field(default_factory=dict)
    resize: tuple[int, int] | None = None  # (height, width); None keeps the recorded size


class InstructionSource(_Spec):
    """One place to look for the task instruction; a profile tries its list in order."""

    metadata: str | None = None  # MCAP metadata record name ...
    key: str | None = None  # ... and key (also the key inside a JSON sidecar)
    topic: str | None = None  # or a channel ...
    field: str = ""  # ... and field (the first message wins)
    sidecar: str | None = None  # or a file next to the MCAP: "{stem}.txt" / "{stem}.json"


class ResampleSpec(_Spec):
    method: Literal["hold", "nearest"] = "hold"
    max_skew_s: float = 0.1  # a stream with no sample this close to a clock tick is a gap


class IdleSpec(_Spec):
    """Head/tail frames where nothing moves are dropped (the rig was waiting)."""

    enabled: bool = True
    position_m: float = 5e-4
    angle_rad: float = 5e-3
    gripper: float = 1e-2
    keep: int = 0  # extra still frames kept before the first and after the last motion


class LimitsSpec(_Spec):
    """Plausibility bounds after unit conversion: values beyond them mean wrong units."""

    position_m: float = 3.0
    angle_rad: float = 6.3
    step_m: float = 0.5
    step_rad: float = 3.2


class Profile(_Spec):
    name: str
    description: str = ""
    fps: int = 20
    stamp: Stamp = "log_time"
    #: samples of one channel with the same stamp: reject the file, drop the repeats, or drop only
    #: repeats whose payload is byte-identical (a re-sent message; a different one is still an
    #: error)
    duplicate_stamps: Literal["error", "drop", "dedupe"] = "error"
    state: PoseSpec
    gripper: GripperSpec | None = None
    action: ActionSpec
    cameras: CamerasSpec = CamerasSpec()
    instruction: list[InstructionSource] = Field(default_factory=list)
    resample: ResampleSpec = ResampleSpec()
    idle: IdleSpec = IdleSpec()
    limits: LimitsSpec = LimitsSpec()
    min_frames: int = 2

    @model_validator(mode="after")
    def _gripper_somewhere(self) -> Profile:
        if self.state.gripper is None and self.gripper is None:
            raise ValueError("the gripper needs a source: state.gripper or a gripper channel")
        return self


def load_profile(name_or_path: str | Path) -> Profile:
    """A preset name (`ingest/<name>.yaml` on the config search path) or a path to a YAML
    profile."""
    p = Path(name_or_path)
    data = load_preset("ingest", str(name_or_path))
    data.setdefault("name", p.stem)
    try:
        return Profile.model_validate(data)
    except ValidationError as e:
        raise ValueError(f"ingest profile {name_or_path}: {first_error(e, 'profile')}") from None
