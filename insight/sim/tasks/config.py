"""The YAML task schema. A new task is a new `configs/tasks/<name>.yaml`, no code.

Predicates, gap motions and scripts are written as single-key mappings `{name: {params}}`
naming an entry of the matching library; they are checked when the file is loaded so a typo
fails with the file and field in the message instead of mid-rollout.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_validator,
)

from insight.config import PresetError, first_error, load_yaml, merged
from insight.robots.safety import SafetyLimits
from insight.schemas import HOME_STEP, GripperEvent, MotionTag, PrimitiveSpec, TaskSpec
from insight.sim.objects import BUILDERS
from insight.sim.tasks.calls import split_call
from insight.sim.tasks.gaps import GAPS
from insight.sim.tasks.predicates import check_predicate
from insight.sim.tasks.scripts import SCRIPTS


class Placement(BaseModel):
    """Random placement ranges, sampled uniformly at reset (metres / radians, base frame)."""

    model_config = ConfigDict(extra="forbid")
    x: tuple[float, float] = (0.0, 0.0)
    y: tuple[float, float] = (0.0, 0.0)
    z: float | None = None  # default: the builder's resting height
    # one range, or several sampled uniformly over their union (headings an arm can reach)
    yaw: tuple[float, float] | list[tuple[float, float]] = (0.0, 0.0)
    side: bool = False  # lay the object on its side (local +z horizontal, then yawed)
    min_dist: dict[str, float] = Field(
        default_factory=dict
    )  # xy clearance to objects placed before


class ObjectConfig(BaseModel):
    model_config = ConfigDict(extra="forbid")
    builder: str
    params: dict[str, Any] = Field(default_factory=dict)
    place: Placement = Field(default_factory=Placement)

    @field_validator("builder")
    @classmethod
    def _known(cls, v: str) -> str:
        if v not in BUILDERS:
            raise ValueError(f"unknown object builder {v!r} (known: {', '.join(sorted(BUILDERS))})")
        return v


#: what a `HOME_STEP` is done by: the hand back at the home pose, fingers open
HOME_DONE: dict[str, dict] = {"at_home": {}}


class StepConfig(BaseModel):
    """One primitive of the plan: its label and motion signature plus privileged helpers.

    A `HOME_STEP` has neither script nor gap (the env's `home()` runs it) and is done
    `HOME_DONE`."""

    model_config = ConfigDict(extra="forbid")
    label: str
    dominant_axis: MotionTag | None = None
    direction: int = 0
    gripper_event: GripperEvent = GripperEvent.NONE
    note: str = ""
    done: dict[str, Any] | None = None  # predicate: is this primitive complete?
    script: dict[str, Any] | None = None  # scripted demonstrator for a base primitive
    gap: dict[str, Any] | None = None  # ground-truth single-axis motion (acquisition primitives)

    @model_validator(mode="after")
    def _libraries(self) -> StepConfig:
        if self.label == HOME_STEP:  # the robot's own homing routine runs it, in demos and trials
            if self.script is not None or self.gap is not None:
                raise ValueError(
                    f"step {self.label!r} is the robot's homing routine: it takes no script "
                    "or gap motion"
                )
            if self.done is None:
                self.done = dict(HOME_DONE)
        if self.done is not None:
            check_predicate(self.done)
        if self.script is not None:
            split_call(self.script, SCRIPTS, "script")
        if self.gap is not None:
            split_call(self.gap, GAPS, "gap motion")
        if self.script is None and self.gap is None and self.label != HOME_STEP:
            raise ValueError(f"step {self.label!r} needs a script or a gap motion")
        return self

    def primitive(self) -> PrimitiveSpec:
        return PrimitiveSpec(
            label=self.label,
            dominant_axis=self.dominant_axis,
            direction=self.direction,
            gripper_event=self.gripper_event,
            note=self.note,
        )


class Workspace(BaseModel):
    """The task's TCP box (m, base frame): inside the robot's box, and what the env clips to."""

    model_config = ConfigDict(extra="forbid")
    min: tuple[float, float, float]
    max: tuple[float, float, float]

    @model_validator(mode="after")
    def _ordered(self) -> Workspace:
        if any(lo >= hi for lo, hi in zip(self.min, self.max, strict=True)):
            raise ValueError(
                f"min {list(self.min)} must be below max {list(self.max)} on every axis"
            )
        return self


class RobotVariant(BaseModel):
    """What a task changes for one sim robot, where that robot cannot do what the others do (the
    YAML says why): merged into the task as loaded for it, dicts key by key, anything else
    replaced. `objects` by object name; `plan` by step label (every step of that label), only its
    script and gap, so the primitives (labels, motion signatures, done checks) stay the task's."""

    model_config = ConfigDict(extra="forbid")
    objects: dict[str, dict[str, Any]] = Field(default_factory=dict)
    plan: dict[str, dict[Literal["script", "gap"], dict[str, Any]]] = Field(default_factory=dict)


class TaskConfig(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str
    instruction: str
    kind: Literal["base", "acquisition"]
    objects: dict[str, ObjectConfig]
    joints: dict[str, tuple[float, float]] = Field(default_factory=dict)  # initial joint ranges
    success: dict[str, Any]
    plan: list[StepConfig] = Field(min_length=1)
    workspace: Workspace | None = None  # default: the robot's box
    release_at_home: bool = True  # see TaskSpec.release_at_home
    robots: dict[str, RobotVariant] = Field(default_factory=dict)  # sim robot name -> its variant
    _file: Path | None = PrivateAttr(default=None)  # where it was loaded from, for error messages

    @model_validator(mode="after")
    def _one_check_per_label(self) -> TaskConfig:
        """A label the plan repeats is one primitive: one done check (checks look steps up by
        label)."""
        seen: dict[str, StepConfig] = {}
        for step in self.plan:
            first = seen.setdefault(step.label, step)
            if first.done != step.done:
                raise ValueError(
                    f"plan step {step.label!r} appears twice with different done checks "
                    f"({first.done} and {step.done}): give both the same (e.g. an 'any' of them)"
                )
        return self

    @field_validator("success")
    @classmethod
    def _success(cls, v: dict) -> dict:
        check_predicate(v)
        return v

    def task_spec(self) -> TaskSpec:
        return TaskSpec(
            name=self.name,
            instruction=self.instruction,
            plan=[s.primitive() for s in self.plan],
            release_at_home=self.release_at_home,
        )

    def workspace_limits(
        self, robot: SafetyLimits, home: Sequence[float] | np.ndarray
    ) -> SafetyLimits:
        """The robot's limits with the box narrowed to `workspace`, which must hold the robot's box
        and the home position."""
        if self.workspace is None:
            return robot
        where = f"{self._file or f'task {self.name}'}: field workspace"
        w = self.workspace
        for i, axis in enumerate("xyz"):
            if w.min[i] < robot.box_min[i]:
                raise PresetError(
                    f"{where}.min: {axis} {w.min[i]} is outside the robot's box "
                    f"(min {list(robot.box_min)})"
                )
            if w.max[i] > robot.box_max[i]:
                raise PresetError(
                    f"{where}.max: {axis} {w.max[i]} is outside the robot's box "
                    f"(max {list(robot.box_max)})"
                )
            if not w.min[i] <= home[i] <= w.max[i]:
                raise PresetError(
                    f"{where}: the home position {[round(float(v), 4) for v in home]} must lie "
                    f"inside it ({axis} {w.min[i]}..{w.max[i]})"
                )
        return dataclasses.replace(robot, box_min=w.min, box_max=w.max)

    def step(self, label: str) -> StepConfig:
        """The plan step of `label`; `HOME_STEP` exists in every task (a VLM may plan it
        anywhere)."""
        for s in self.plan:
            if s.label == label:
                return s
        if label == HOME_STEP:
            return StepConfig(label=HOME_STEP)
        raise ValueError(
            f"task {self.name!r} has no primitive {label!r} (plan: {[s.label for s in self.plan]})"
        )


def load_task_file(path: Path, robot: str | None = None) -> TaskConfig:
    """The task in `path`, with its variant for sim robot `robot` merged in if it has one."""
    data = load_yaml(path)
    cfg = _validate(data, path)
    variant = cfg.robots.get(robot) if robot else None
    if variant is not None:
        cfg = _validate(_with_variant(data, variant, f"{path}: field robots.{robot}"), path)
    cfg._file = Path(path)
    return cfg


def _validate(data: Any, path: Path) -> TaskConfig:
    try:
        return TaskConfig.model_validate(data)
    except ValidationError as e:
        raise PresetError(f"{path}: field {first_error(e, '(top level)')}") from None


def _with_variant(data: dict, variant: RobotVariant, where: str) -> dict:
    out = dict(data)
    objects = dict(out.get("objects") or {})
    for name, obj_change in variant.objects.items():
        if name not in objects:
            raise PresetError(f"{where}.objects: the task has no object {name!r}")
        objects[name] = merged(objects[name], obj_change)
    out["objects"] = objects
    plan = list(out.get("plan") or [])
    for label, step_change in variant.plan.items():
        hits = [i for i, step in enumerate(plan) if step.get("label") == label]
        if not hits:
            raise PresetError(f"{where}.plan: the task has no step {label!r}")
        for i in hits:
            plan[i] = merged(plan[i], step_change)
    out["plan"] = plan
    return out
