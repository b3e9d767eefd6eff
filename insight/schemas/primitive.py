"""Primitives, plans, gap proposals and verdicts: the VLM's vocabulary of contracts."""

from __future__ import annotations

from enum import Enum
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

Axis = Literal["dx", "dy", "dz", "drx", "dry", "drz"]
AXES: tuple[Axis, ...] = ("dx", "dy", "dz", "drx", "dry", "drz")

#: The reserved plan step every robot runs with its own homing routine (`RobotEnv.home()`): always
#: offered to the planner, never a skill gap, never sent to the policy and never trained on.
HOME_STEP = "return to home"


class MotionTag(str, Enum):  # noqa: UP042 - a StrEnum would change str() and format()
    """Dominant end-effector motion of a frame (the paper's dominant-axis tag)."""

    XY = "xy"
    Z = "z"
    RXY = "rxy"
    RZ = "rz"
    IDLE = "idle"


class GripperEvent(str, Enum):  # noqa: UP042 - a StrEnum would change str() and format()
    OPEN = "open"
    CLOSE = "close"
    NONE = "none"


class Primitive(BaseModel):
    """A vocabulary entry: a language label and its expected motion signature."""

    model_config = ConfigDict(frozen=True)

    label: str
    dominant_axis: MotionTag | None = None
    direction: int = 0  # sign along the dominant axis, 0 when not constrained (e.g. "xy")
    gripper_event: GripperEvent = GripperEvent.NONE


class Plan(BaseModel):
    """The planner's JSON reply (PLAN role)."""

    primitive_sequence: list[str] = Field(min_length=1)
    step_notes: list[str] = Field(default_factory=list)
    skill_gaps: list[str] = Field(default_factory=list)
    reasoning: str = ""
    confidence: float = Field(default=1.0, ge=0.0, le=1.0)
    requires_new_primitive: bool = False

    @model_validator(mode="after")
    def _gaps_in_sequence(self) -> Plan:
        missing = [g for g in self.skill_gaps if g not in self.primitive_sequence]
        if missing:
            raise ValueError(f"skill_gaps not in primitive_sequence: {missing}")
        if bool(self.skill_gaps) != self.requires_new_primitive:
            raise ValueError(
                "requires_new_primitive must be true exactly when skill_gaps is non-empty"
            )
        return self


class GapProposal(BaseModel):
    """The single-axis motion proposed for one primitive gap (PROPOSE role)."""

    current_state: str = ""
    target_state: str = ""
    reasoning: str = ""
    axis: Axis
    signed_magnitude_m: float = 0.0
    signed_magnitude_deg: float = 0.0
    already_complete: bool = False

    @model_validator(mode="after")
    def _single_axis(self) -> GapProposal:
        rotation = self.axis.startswith("dr")
        if self.signed_magnitude_m != 0.0 and self.signed_magnitude_deg != 0.0:
            raise ValueError(
                "only one of signed_magnitude_m / signed_magnitude_deg may be non-zero"
            )
        if rotation and self.signed_magnitude_m != 0.0:
            raise ValueError(f"axis {self.axis} is a rotation: use signed_magnitude_deg")
        if not rotation and self.signed_magnitude_deg != 0.0:
            raise ValueError(f"axis {self.axis} is a translation: use signed_magnitude_m")
        return self

    @property
    def is_rotation(self) -> bool:
        return self.axis.startswith("dr")

    @property
    def magnitude(self) -> float:
        """Signed magnitude in SI units (m or rad)."""
        import math

        return (
            math.radians(self.signed_magnitude_deg) if self.is_rotation else self.signed_magnitude_m
        )


class OracleVerdict(BaseModel):
    completed: bool
    reasoning: str = ""


class GapAttempt(BaseModel):
    """An earlier, rejected trial's proposal for the same gap, fed to the next proposal
    (failure-aware proposals): what was tried, whether the step looked done right after it
    (a VLM completion check, None if not asked), and why the oracle rejected the trial."""

    axis: Axis
    signed_magnitude_m: float = 0.0
    signed_magnitude_deg: float = 0.0
    looked_done: bool | None = None
    oracle_reasoning: str = ""

    @classmethod
    def of(
        cls, proposal: GapProposal, looked_done: bool | None, oracle_reasoning: str
    ) -> GapAttempt:
        return cls(
            axis=proposal.axis,
            signed_magnitude_m=proposal.signed_magnitude_m,
            signed_magnitude_deg=proposal.signed_magnitude_deg,
            looked_done=looked_done,
            oracle_reasoning=oracle_reasoning,
        )


class PrimitiveDone(BaseModel):
    done: bool
    reasoning: str = ""
