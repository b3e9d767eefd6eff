"""Plan decomposition: one VLM call per distinct instruction, a growing primitive vocabulary."""

from __future__ import annotations

import hashlib
import json
import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Protocol

from filelock import FileLock

from insight.config import load_yaml, preset_files
from insight.schemas import HOME_STEP, Plan, Primitive, PrimitiveSpec, TaskSpec
from insight.segmentation.signatures import from_spec, infer_signature

log = logging.getLogger(__name__)


class Planner(Protocol):
    """The part of `insight.vlm.base.VLM` plan decomposition needs."""

    def segment_plan(self, instruction: str, example_primitives: list[str]) -> Plan: ...


def task_specs() -> list[TaskSpec]:
    """TaskSpecs of the tasks on the config search path (only name, instruction and plan signatures
    read)."""
    fields = set(PrimitiveSpec.model_fields)
    specs = []
    for path in preset_files("tasks").values():
        data = load_yaml(path)
        try:
            plan = [
                PrimitiveSpec(**{k: v for k, v in s.items() if k in fields}) for s in data["plan"]
            ]
            specs.append(
                TaskSpec(
                    name=data.get("name", path.stem), instruction=data["instruction"], plan=plan
                )
            )
        except (KeyError, TypeError, ValueError) as e:
            log.warning("skipping task spec %s: %s", path.name, e)
    return specs


class Vocabulary:
    """Known primitives with signatures; persisted as JSON when given a path."""

    def __init__(
        self, examples: list[str], specs: Sequence[TaskSpec] = (), path: Path | None = None
    ):
        self.path = Path(path) if path else None
        self.entries: dict[str, Primitive] = {}
        self.added: list[str] = []
        for label in examples:
            self.entries[label] = infer_signature(label)
        for spec in specs:
            for p in spec.plan:
                self.entries[p.label] = from_spec(p)
        if self.path and self.path.is_file():
            for row in json.loads(self.path.read_text()):
                self.entries.setdefault(row["label"], Primitive.model_validate(row))

    def labels(self) -> list[str]:
        return list(self.entries)

    def add(self, labels: list[str]) -> list[str]:
        """Add unknown labels (signature inferred from words); returns the new ones. `HOME_STEP`
        is never one: it is the robot's routine, not a primitive to learn."""
        new = [lab for lab in dict.fromkeys(labels) if lab not in self.entries and lab != HOME_STEP]
        self.added += new
        for lab in new:
            self.entries[lab] = infer_signature(lab)
            log.info("vocabulary grows: %r (%s)", lab, self.entries[lab].dominant_axis)
        if new and self.path:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with FileLock(str(self.path) + ".lock"):
                rows = json.loads(self.path.read_text()) if self.path.is_file() else []
                have = {r["label"] for r in rows}
                rows += [
                    self.entries[lab].model_dump(mode="json") for lab in new if lab not in have
                ]
                self.path.write_text(json.dumps(rows, indent=1))
        return new


class PlanCache:
    """Plans keyed by instruction + examples + prompt version (+ VLM identity), on disk if a dir."""

    def __init__(self, directory: Path | None = None, salt: str = ""):
        self.directory = Path(directory) if directory else None
        self.salt = salt
        self.memory: dict[str, Plan] = {}
        self.calls = 0

    def key(self, instruction: str, examples: list[str]) -> str:
        blob = json.dumps([instruction, examples, self.salt])
        return hashlib.sha256(blob.encode()).hexdigest()[:24]

    def get(self, vlm: Planner, instruction: str, examples: list[str]) -> Plan:
        key = self.key(instruction, examples)
        if key in self.memory:
            return self.memory[key]
        path = self.directory / f"{key}.json" if self.directory else None
        if path and path.is_file():
            plan = Plan.model_validate_json(path.read_text())
        else:
            plan = vlm.segment_plan(instruction, examples)
            self.calls += 1
            if path:
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_text(plan.model_dump_json(indent=1))
        self.memory[key] = plan
        return plan


def plan_primitives(
    plan: Plan, instruction: str, vocabulary: Vocabulary, specs: Sequence[TaskSpec] = ()
) -> list[Primitive]:
    """Signatures for a plan: the task's own spec, then the vocabulary, then word rules.

    Labels the vocabulary does not know (e.g. the plan's skill gaps) are added to it.
    """
    vocabulary.add(plan.primitive_sequence)
    known = {
        HOME_STEP: Primitive(label=HOME_STEP),
        **vocabulary.entries,
    }  # homing: no fixed signature
    for spec in specs:
        if spec.instruction == instruction:
            known.update({p.label: from_spec(p) for p in spec.plan})
    return [known[label] for label in plan.primitive_sequence]
