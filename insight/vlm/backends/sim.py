"""Offline VLM grounded in the simulator's privileged state, with an optional error model.

Plans come from the task's known structure (the attached env's `task_spec()`, or the task
registry by instruction); gaps are plan steps missing from the vocabulary; gap motions come
from `gap_motion()`; oracle and completion checks from the task predicates. The error model
(`vlm.sim`) then corrupts answers at configured rates so the flywheel can be tested against
a fallible VLM. Images are accepted and ignored.
"""

from __future__ import annotations

import math
import random
import re
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from insight.robots.base import GroundingSource
from insight.schemas import AXES, GapProposal, GripperEvent, MotionTag, OracleVerdict, Plan
from insight.schemas import PrimitiveDone, PrimitiveSpec, TaskSpec
from insight.schemas.vlm import BoundaryRefinement, FrameAlignment
from insight.vlm.base import VLM, Answer, Request
from insight.vlm.config import VLMConfig
from insight.vlm.errors import VLMError
from insight.vlm.registry import register_backend
from insight.vlm.validation import ReplyRejected, check_reply

TaskLookup = Callable[[str], TaskSpec | None]
_DOM = re.compile(r"dom=(?P<sign>[+-]?)(?P<axis>rxy|rx|ry|rz|xy|x|y|z|idle|none)\b")
_GRIP = re.compile(r"grip(?:per)?[_ ]?(?:event)?=(?P<event>open|close)\b")
_TAGS = {"x": MotionTag.XY, "y": MotionTag.XY, "xy": MotionTag.XY, "z": MotionTag.Z,
         "rx": MotionTag.RXY, "ry": MotionTag.RXY, "rxy": MotionTag.RXY, "rz": MotionTag.RZ,
         "idle": MotionTag.IDLE, "none": MotionTag.IDLE}


def _registry_lookup(instruction: str) -> TaskSpec | None:
    """The sim task registry, imported only when needed (it is optional for this layer)."""
    from insight.sim.tasks.registry import spec_for_instruction

    return spec_for_instruction(instruction)


@register_backend("sim")
class SimVLM(VLM):
    backend = "sim"

    def __init__(
        self, config: VLMConfig, *, store_root: Path | None = None,
        grounding: GroundingSource | None = None, task_lookup: TaskLookup | None = None,
    ) -> None:
        super().__init__(config, store_root=store_root)
        self.grounding = grounding
        self.task_lookup = task_lookup or _registry_lookup
        self.rng = random.Random(config.sim.seed)
        self._known: dict[str, PrimitiveSpec] = {}  # label -> motion signature, for alignment

    @property
    def model(self) -> str:
        return "grounded"

    def attach(self, grounding: GroundingSource | None) -> None:
        """Point the backend at the env whose state it reports (None detaches)."""
        self.grounding = grounding

    def _answer(self, req: Request) -> Answer:
        if self.config.sim.latency_s:
            time.sleep(self.config.sim.latency_s)
        result = getattr(self, f"_{req.role}")(req.fields)
        try:
            check_reply(result, req.fields, self.config.bounds)
        except ReplyRejected as e:  # a task definition that cannot be expressed as a reply
            raise VLMError(req.role, f"grounded answer rejected: {e}") from None
        return Answer(result)

    # ---------------------------------------------------------------- grounding
    def _env(self, role: str) -> GroundingSource:
        if self.grounding is None:
            raise VLMError(role, "the sim backend needs a GroundingSource: pass grounding= to "
                                 "make_vlm or call attach(env)")
        return self.grounding

    def _spec(self, role: str, instruction: str) -> TaskSpec:
        if self.grounding is not None:
            spec = self.grounding.task_spec()
        else:
            spec = self._lookup(role, instruction)
        self._known.update({p.label: p for p in spec.plan})
        return spec

    def _lookup(self, role: str, instruction: str) -> TaskSpec:
        try:
            spec = self.task_lookup(instruction)
        except ImportError as e:
            raise VLMError(role, f"no env attached and the task registry is unavailable ({e})") from None
        except (KeyError, ValueError) as e:
            raise VLMError(role, f"no known task for instruction {instruction!r}: {e}") from None
        if spec is None:
            raise VLMError(role, f"no known task for instruction {instruction!r}")
        return spec

    def _flip(self, truth: bool, fp_rate: float, fn_rate: float) -> bool:
        return (self.rng.random() >= fn_rate) if truth else (self.rng.random() < fp_rate)

    # -------------------------------------------------------------------- roles
    def _plan(self, f: dict, role: str = "plan") -> Plan:
        spec = self._spec(role, f["instruction"])
        vocab = set(f["vocabulary"])
        gaps = list(dict.fromkeys(lab for lab in spec.labels() if lab not in vocab))
        return Plan(
            primitive_sequence=spec.labels(), step_notes=[p.note for p in spec.plan],
            skill_gaps=gaps, requires_new_primitive=bool(gaps), confidence=1.0,
            reasoning=f"grounded in task {spec.name!r}: {len(gaps)} of {len(spec.plan)} steps "
                      "are outside the vocabulary",
        )

    def _segment_plan(self, f: dict) -> Plan:
        return self._plan(f, "segment_plan")

    def _propose_gap(self, f: dict) -> GapProposal:
        env, label, em, b = self._env("propose_gap"), f["label"], self.config.sim, self.config.bounds
        motion = env.gap_motion(label)
        if env.is_primitive_done(label):
            return GapProposal(axis=motion.axis, already_complete=True,
                               reasoning=f"grounded: {label!r} already holds")
        axis = motion.axis
        if self.rng.random() < em.wrong_axis_rate:  # confuse it with an axis of the same kind
            same_kind = [a for a in AXES if a.startswith("dr") == axis.startswith("dr") and a != axis]
            axis = self.rng.choice(same_kind)
        mag = motion.magnitude * (1.0 + self.rng.gauss(0.0, em.magnitude_noise))
        if axis.startswith("dr"):
            deg = max(-b.max_rotation_deg, min(b.max_rotation_deg, math.degrees(mag)))
            m_kw = {"signed_magnitude_deg": deg}
        else:
            m_kw = {"signed_magnitude_m": max(-b.max_translation_m, min(b.max_translation_m, mag))}
        return GapProposal(axis=axis, **m_kw, reasoning=f"grounded: {label!r} via {axis}",
                           current_state="from simulator state", target_state=label)

    def _oracle(self, f: dict) -> OracleVerdict:
        truth = self._env("oracle").is_success()
        em = self.config.sim
        said = self._flip(truth, em.oracle_false_positive_rate, em.oracle_false_negative_rate)
        return OracleVerdict(completed=said, reasoning=f"grounded: task success is {truth}")

    def _primitive_done(self, f: dict) -> PrimitiveDone:
        truth = self._env("primitive_done").is_primitive_done(f["label"])
        em = self.config.sim
        said = self._flip(truth, em.done_false_positive_rate, em.done_false_negative_rate)
        return PrimitiveDone(done=said, reasoning=f"grounded: {f['label']!r} done is {truth}")

    def _align_frames(self, f: dict) -> FrameAlignment:
        bounds = _align(self._signatures(f["plan_labels"]), f["captions"])
        return FrameAlignment(boundaries=bounds, reasoning="grounded: motion tags vs plan signatures")

    def _refine_boundary(self, f: dict) -> BoundaryRefinement:
        (b,) = _align(self._signatures([f["before_label"], f["after_label"]]), f["captions"])
        return BoundaryRefinement(frame=f["first_index"] + b, reasoning="grounded: tag change point")

    def _signatures(self, labels: Sequence[str]) -> list[PrimitiveSpec | None]:
        if self.grounding is not None:
            self._known.update({p.label: p for p in self.grounding.task_spec().plan})
        return [self._known.get(lab) for lab in labels]


def _frame_cost(caption: str, spec: PrimitiveSpec | None) -> float:
    """0 when a frame's motion tag fits a step's signature, 1 when it contradicts it."""
    dom, grip = _DOM.search(caption), _GRIP.search(caption)
    if spec is None or dom is None:
        return 0.5
    tag = _TAGS[dom["axis"]]
    if spec.gripper_event != GripperEvent.NONE:
        return 0.0 if (grip and grip["event"] == spec.gripper_event.value) or tag == MotionTag.IDLE else 1.0
    if spec.dominant_axis is None:
        return 0.5
    if tag == MotionTag.IDLE:
        return 0.5
    sign = {"+": 1, "-": -1}.get(dom["sign"], 0)
    fits = tag == spec.dominant_axis and (spec.direction == 0 or sign in (0, spec.direction))
    return 0.0 if fits else 1.0


def _align(specs: list[PrimitiveSpec | None], captions: Sequence[str]) -> list[int]:
    """Monotone assignment of frames to steps (>= 1 frame each) minimizing total cost."""
    n_s, n_f = len(specs), len(captions)
    inf = float("inf")
    cost = [[_frame_cost(c, s) for c in captions] for s in specs]
    dp = [[inf] * n_f for _ in range(n_s)]
    came_from_prev = [[False] * n_f for _ in range(n_s)]
    dp[0][0] = cost[0][0]
    for fi in range(1, n_f):
        for si in range(min(fi + 1, n_s)):
            stay = dp[si][fi - 1]
            enter = dp[si - 1][fi - 1] if si else inf
            came_from_prev[si][fi] = enter < stay
            dp[si][fi] = min(stay, enter) + cost[si][fi]
    bounds, si = [], n_s - 1
    for fi in range(n_f - 1, 0, -1):
        if si and came_from_prev[si][fi]:
            bounds.append(fi)
            si -= 1
    return bounds[::-1]
