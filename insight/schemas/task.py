"""Task definitions shared by the simulator, the offline VLM and the flywheel."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from insight.schemas.primitive import Axis, GripperEvent, MotionTag


class GapMotion(BaseModel):
    """Ground-truth single-axis motion that solves a gap (used by the grounded `sim` VLM)."""

    model_config = ConfigDict(frozen=True)

    axis: Axis
    magnitude: float  # SI: metres for translation, radians for rotation


class PrimitiveSpec(BaseModel):
    """One step of a task's known plan, with its motion signature."""

    model_config = ConfigDict(frozen=True)

    label: str
    dominant_axis: MotionTag | None = None
    direction: int = 0
    gripper_event: GripperEvent = GripperEvent.NONE
    note: str = ""


class TaskSpec(BaseModel):
    """What a task is: its instruction and the primitive plan that solves it."""

    name: str
    instruction: str
    plan: list[PrimitiveSpec] = Field(min_length=1)
    # the retreat home at the end of a trial opens the gripper first (a hand still closed on a
    # drawer handle would drag it); False for a task whose goal is to hold what it took (scoop)
    release_at_home: bool = True

    def labels(self) -> list[str]:
        return [p.label for p in self.plan]
