"""Offline VLM grounded in the simulator's privileged state, erring like a real one.

Answers start from the task's known structure (the attached env's `task_spec()`, or the task
registry by instruction), the exact gap motion (`gap_motion()`) and the task predicates, and the
error model (`vlm.sim`, configs/vlm/sim.yaml) then makes them fallible: plans are reworded,
shortened or merged; proposals come from a noisy reading of the state, rounded, sometimes about
the wrong axis or with the wrong sign; judgements err more the closer the state is to the
predicate's threshold (`success_margin` / `primitive_margin`); segmentation boundaries land a
few frames off or at another motion change. Images are accepted and never looked at. Each
request draws from its own generator, seeded by the error model's seed and the request (images
included): the same state asked the same way gives the same answer, as a temperature-0 model
would, and different trials draw independently.
"""

from __future__ import annotations

import math
import random
import re
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from insight.robots.base import GroundingSource
from insight.schemas import (
    AXES,
    HOME_STEP,
    Axis,
    GapProposal,
    GripperEvent,
    MotionTag,
    OracleVerdict,
    Plan,
    PrimitiveDone,
    PrimitiveSpec,
    TaskSpec,
)
from insight.schemas.vlm import BoundaryRefinement, FrameAlignment
from insight.vlm.base import VLM, Answer, Request
from insight.vlm.config import VLMConfig
from insight.vlm.errors import VLMError, after_repairs
from insight.vlm.registry import register_backend
from insight.vlm.validation import ReplyRejected, check_reply

TaskLookup = Callable[[str], TaskSpec | None]
_DOM = re.compile(r"dom=(?P<sign>[+-]?)(?P<axis>rxy|rx|ry|rz|xy|x|y|z|idle|none)\b")
_GRIP = re.compile(r"grip(?:per)?[_ ]?(?:event)?=(?P<event>open|close)\b")
_TAGS = {
    "x": MotionTag.XY,
    "y": MotionTag.XY,
    "xy": MotionTag.XY,
    "z": MotionTag.Z,
    "rx": MotionTag.RXY,
    "ry": MotionTag.RXY,
    "rxy": MotionTag.RXY,
    "rz": MotionTag.RZ,
    "idle": MotionTag.IDLE,
    "none": MotionTag.IDLE,
}
#: first-word synonyms a planner substitutes; the result is not a known label (the plan is re-asked)
_SYNONYMS = {
    "move": "bring",
    "close": "shut",
    "open": "release",
    "lift": "raise",
    "lower": "bring down",
    "push": "shove",
    "pull": "draw",
    "rotate": "turn",
    "tilt": "tip",
    "twist": "turn",
}
_AS_GIVEN = "as the task structure gives it"  # a plan's reasoning when no planning error was drawn


def _registry_lookup(instruction: str) -> TaskSpec | None:
    """The sim task registry, imported only when needed (it is optional for this layer)."""
    from insight.sim.tasks.registry import spec_for_instruction

    return spec_for_instruction(instruction)


def _margin(env: GroundingSource, method: str, *args) -> float:
    fn = getattr(env, method, None)
    return float(fn(*args)) if fn is not None else math.inf


@register_backend("sim")
class SimVLM(VLM):
    backend = "sim"

    def __init__(
        self,
        config: VLMConfig,
        *,
        store_root: Path | None = None,
        grounding: GroundingSource | None = None,
        task_lookup: TaskLookup | None = None,
    ) -> None:
        super().__init__(config, store_root=store_root)
        self.grounding = grounding
        self.task_lookup = task_lookup or _registry_lookup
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
        rng = random.Random(f"{self.config.sim.seed}|{req.fingerprint()}")
        answer = getattr(self, f"_{req.role}")
        repairs = self.config.retry.max_repairs
        for attempt in range(1, repairs + 2):  # a rejected reply is asked again, as in chat
            result = answer(req.fields, rng)
            try:
                return Answer(check_reply(result, req.fields, self.config.bounds), attempts=attempt)
            except ReplyRejected as e:
                reason = e
        raise VLMError(
            req.role, f"grounded answer rejected after {after_repairs(repairs)}: {reason}"
        )

    # ---------------------------------------------------------------- grounding
    def _env(self, role: str) -> GroundingSource:
        if self.grounding is None:
            raise VLMError(
                role,
                "the sim backend needs a GroundingSource: pass grounding= to "
                "make_vlm or call attach(env)",
            )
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
            raise VLMError(
                role, f"no env attached and the task registry is unavailable ({e})"
            ) from None
        except (KeyError, ValueError) as e:
            raise VLMError(role, f"no known task for instruction {instruction!r}: {e}") from None
        if spec is None:
            raise VLMError(role, f"no known task for instruction {instruction!r}")
        return spec

    def _judge(self, truth: bool, margin: float, role: str, rng: random.Random) -> bool:
        return truth != (rng.random() < self.config.sim.judgement_error(truth, margin, role))

    # -------------------------------------------------------------------- roles
    def _plan(self, f: dict, rng: random.Random, role: str = "plan") -> Plan:
        spec = self._spec(role, f["instruction"])
        vocab = set(f["vocabulary"])
        labels, notes = spec.labels(), [p.note for p in spec.plan]  # a task's home steps included
        listed = [lab for lab in labels if lab not in vocab and lab != HOME_STEP]
        what = _AS_GIVEN
        # segmentation's plan stays exact: it is asked once per instruction and cached, so one
        # drawn error would mislabel every demo of a task at once (not a per-demo rate the
        # segmentation benchmark could measure), and its steps label the base demos the policy
        # learns from; what the segmentation roles get wrong is where boundaries fall
        # (align_frames / refine_boundary below). A run's plans are in its `plans` record.
        if role == "plan":
            labels, notes, listed, what = self._misplan(labels, notes, listed, vocab, rng)
        gaps = list(dict.fromkeys(lab for lab in listed if lab in labels))
        return Plan(
            primitive_sequence=labels,
            step_notes=notes,
            skill_gaps=gaps,
            requires_new_primitive=bool(gaps),
            confidence=1.0,
            reasoning=f"{len(gaps)} of {len(labels)} steps are outside the vocabulary; plan {what}",
        )

    def _misplan(
        self,
        labels: list[str],
        notes: list[str],
        listed: list[str],
        vocab: set[str],
        rng: random.Random,
    ) -> tuple[list[str], list[str], list[str], str]:
        """At most one planning error per plan: a reworded known label, a dropped or a merged
        step."""
        em = self.config.sim
        u, labels, notes = rng.random(), list(labels), list(notes)
        known = [i for i, lab in enumerate(labels) if lab in vocab]
        reword, drop = em.rate("plan_reword_rate"), em.rate("plan_drop_rate")
        if u < reword and known:
            i = rng.choice(known)
            first, _, rest = labels[i].partition(" ")
            if rng.random() < 0.5:  # cosmetic: case, an article, a full stop; maybe called new
                labels[i] = (
                    f"{first.capitalize()} the {rest}." if rest else f"{first.capitalize()}."
                )
                if rng.random() < 0.5:
                    listed = [*listed, labels[i]]
                return labels, notes, listed, f"with step {i + 1} reworded"
            labels[i] = f"{_SYNONYMS.get(first, first + ' carefully')} {rest}".strip()
            return labels, notes, listed, f"with step {i + 1} said in other words"
        if u < reword + drop and len(labels) > 1:
            i = rng.randrange(len(labels))
            del labels[i], notes[i]
            return labels, notes, listed, f"without step {i + 1}"
        if u < reword + drop + em.rate("plan_merge_rate") and len(labels) > 1:
            i = rng.randrange(len(labels) - 1)
            labels[i : i + 2] = [f"{labels[i]} and {labels[i + 1]}"]
            notes[i : i + 2] = [f"{notes[i]}; {notes[i + 1]}".strip("; ")]
            return labels, notes, listed, f"with steps {i + 1} and {i + 2} merged"
        return labels, notes, listed, _AS_GIVEN

    def _segment_plan(self, f: dict, rng: random.Random) -> Plan:
        return self._plan(f, rng, "segment_plan")

    def _propose_gap(self, f: dict, rng: random.Random) -> GapProposal:
        env, label, em, b = (
            self._env("propose_gap"),
            f["label"],
            self.config.sim,
            self.config.bounds,
        )
        motion = env.gap_motion(label)
        done = bool(env.is_primitive_done(label))
        said_done = done != (
            rng.random()
            < em.rate(
                "already_complete_false_negative_rate"
                if done
                else "already_complete_false_positive_rate"
            )
        )
        if said_done:
            return GapProposal(
                axis=motion.axis, already_complete=True, reasoning=f"{label!r} looks achieved"
            )
        short, wrong = self._read_failures(motion.axis, f, rng)
        axis = self._axis(motion.axis, f, wrong, rng)
        rotation = axis.startswith("dr")
        true = math.degrees(motion.magnitude) if rotation else motion.magnitude
        noise = "rotation_noise_deg" if rotation else "translation_noise_m"
        est = (true + rng.gauss(0.0, em.scaled(noise))) * (
            1.0 + rng.gauss(0.0, em.scaled("magnitude_noise"))
        )
        if rng.random() < em.rate("sign_flip_rate"):
            est = -est
        q = em.round_deg if rotation else em.round_m
        est = _round(self._heed_short(_round(est, q, true), axis, rotation, short, rng), q, true)
        bound = b.max_rotation_deg if rotation else b.max_translation_m
        est = max(-bound, min(bound, est))
        m_kw: dict[str, Any] = (
            {"signed_magnitude_deg": est} if rotation else {"signed_magnitude_m": est}
        )
        return GapProposal(
            axis=axis,
            **m_kw,
            reasoning=f"{label!r} via {axis}",
            current_state="read from the simulator state, with noise",
            target_state=label,
        )

    def _read_failures(
        self, true_axis: Axis, f: dict, rng: random.Random
    ) -> tuple[list[dict], list[dict]]:
        """Failure-aware proposals: why the model thinks each earlier attempt whose step still
        looked undone failed, (too small, wrong motion). It reads the cause right (an attempt
        about the step's true axis fell short; one about another axis was the wrong motion)
        except at `wrong_axis_rate`, the rate at which it confuses axes in the first place."""
        short: list[dict] = []
        wrong: list[dict] = []
        if self.config.sim.rate("failure_memory") == 0.0:
            return short, wrong
        misread = self.config.sim.rate("wrong_axis_rate")
        for att in f.get("failed", ()):
            if att["looked_done"] is False:
                right_axis = (att["axis"] == true_axis) != (rng.random() < misread)
                (short if right_axis else wrong).append(att)
        return short, wrong

    def _heed_short(
        self, est: float, axis: Axis, rotation: bool, short: list[dict], rng: random.Random
    ) -> float:
        """With probability `failure_memory` the model answers `failure_step` (relative) past
        the largest attempt of its own estimate's axis and sign that it read as too small, when
        that estimate is no larger. A sign error is not corrected."""
        em = self.config.sim
        key = "signed_magnitude_deg" if rotation else "signed_magnitude_m"
        same = [abs(a[key]) for a in short if a["axis"] == axis and a[key] * est > 0.0]
        if not same or rng.random() >= em.rate("failure_memory"):
            return est
        if abs(est) <= max(same):
            return math.copysign(max(same) * (1.0 + em.failure_step), est)
        return est

    def _axis(self, true_axis: Axis, f: dict, wrong_motion: list[dict], rng: random.Random) -> Axis:
        """The axis the erring model picks: the true one, or another of the same kind.

        A chained gap (`previous` given, same kind) keeps the previous gap's axis, so one axis
        error carries into its pair (tilt forward / tilt back). Failure-aware attempts reweigh:
        an axis whose attempt the model read as the wrong motion loses `failure_memory` of its
        weight, one whose step looked done gains as much."""
        em = self.config.sim
        wrong = em.rate("wrong_axis_rate")
        if wrong == 0.0:
            return true_axis
        same = [a for a in AXES if a.startswith("dr") == true_axis.startswith("dr")]
        prev = f.get("previous")
        if prev and prev["axis"] in same:
            return prev["axis"]
        weight = {a: 1.0 - wrong if a == true_axis else wrong / (len(same) - 1) for a in same}
        keep = 1.0 - em.rate("failure_memory")
        worked = [a for a in f.get("failed", ()) if a["looked_done"]]
        for att in wrong_motion + worked:
            if att["axis"] in weight:
                weight[att["axis"]] *= keep if not att["looked_done"] else 1.0 / max(keep, 0.1)
        if sum(weight.values()) <= 0.0:
            return rng.choice(same)
        return rng.choices(same, weights=[weight[a] for a in same])[0]

    def _oracle(self, f: dict, rng: random.Random) -> OracleVerdict:
        env = self._env("oracle")
        said = self._judge(bool(env.is_success()), _margin(env, "success_margin"), "oracle", rng)
        return OracleVerdict(
            completed=said,
            reasoning=f"the task {'looks' if said else 'does not look'} "
            "achieved in the after image",
        )

    def _primitive_done(self, f: dict, rng: random.Random) -> PrimitiveDone:
        env, label = self._env("primitive_done"), f["label"]
        said = self._judge(
            bool(env.is_primitive_done(label)), _margin(env, "primitive_margin", label), "done", rng
        )
        return PrimitiveDone(
            done=said, reasoning=f"{label!r} {'looks' if said else 'does not look'} done"
        )

    def _align_frames(self, f: dict, rng: random.Random) -> FrameAlignment:
        """The careful reading of the motion tags (`_align`), then per boundary the error model:
        a few frame lines off, or at another motion change between its neighbours."""
        captions = f["captions"]
        exact = _align(self._signatures(f["plan_labels"]), captions)
        edges, changes = [0, *exact, len(captions)], _changes(captions)
        said = [
            self._misplace(b, edges[j], edges[j + 2], changes, "align", rng)
            for j, b in enumerate(exact)
        ]
        bounds = _increasing(said, len(captions))
        what = "grounded: motion tags vs plan signatures"
        return FrameAlignment(
            boundaries=bounds, reasoning=what if bounds == exact else f"{what}, misread"
        )

    def _refine_boundary(self, f: dict, rng: random.Random) -> BoundaryRefinement:
        captions = f["captions"]
        (exact,) = _align(self._signatures([f["before_label"], f["after_label"]]), captions)
        b = self._misplace(exact, 0, len(captions), _changes(captions), "refine", rng)
        b = min(max(b, 1), len(captions) - 1)
        return BoundaryRefinement(
            frame=f["first_index"] + b,
            reasoning="grounded: tag change point" + ("" if b == exact else ", misread"),
        )

    def _misplace(
        self, b: int, lo: int, hi: int, changes: list[int], role: str, rng: random.Random
    ) -> int:
        """Where the erring model puts boundary `b` (frame lines, (lo, hi) the two steps it
        separates): at another motion change of theirs (`<role>_wrong_change_rate`; left where it
        is when they hold none), a few lines off (`<role>_offset_rate`, std
        `<role>_offset_frames`, at least one line), or right."""
        em = self.config.sim
        u, wrong = rng.random(), em.rate(f"{role}_wrong_change_rate")
        if u < wrong:
            other = [c for c in changes if lo < c < hi and abs(c - b) >= 2]
            return rng.choice(other) if other else b
        if u < wrong + em.rate(f"{role}_offset_rate"):
            k = round(rng.gauss(0.0, em.scaled(f"{role}_offset_frames")))
            return b + (k or rng.choice((-1, 1)))
        return b

    def _signatures(self, labels: Sequence[str]) -> list[PrimitiveSpec | None]:
        if self.grounding is not None:
            self._known.update({p.label: p for p in self.grounding.task_spec().plan})
        return [self._known.get(lab) for lab in labels]


#: the caption's per-channel motion, and what the grounded reader counts as moving (per frame)
_MAGNITUDES = re.compile(
    r"\|dxy\|=(?P<xy>[\d.]+) \|dz\|=(?P<z>[\d.]+) \|drxy\|=(?P<rxy>[\d.]+) "
    r"\|drz\|=(?P<rz>[\d.]+)"
)
_DZ = re.compile(r"\bdz=(?P<dz>[+-]?[\d.]+)")
_MOVING = {MotionTag.XY: 0.002, MotionTag.Z: 0.002, MotionTag.RXY: 0.02, MotionTag.RZ: 0.02}
_KIN = {
    MotionTag.XY: (MotionTag.XY, MotionTag.Z),
    MotionTag.Z: (MotionTag.XY, MotionTag.Z),
    MotionTag.RXY: (MotionTag.RXY, MotionTag.RZ),
    MotionTag.RZ: (MotionTag.RXY, MotionTag.RZ),
}


def _moves(caption: str, axis: MotionTag) -> bool:
    mags = _MAGNITUDES.search(caption)
    return mags is not None and float(mags[axis.value]) >= _MOVING[axis]


def _own_axis_moves(caption: str, spec: PrimitiveSpec) -> bool:
    """The step's own axis moves in this frame (the right way for a signed z step), whichever
    axis leads: a diagonal approach is tagged -z, and wrist jitter tags a descent rxy."""
    axis = spec.dominant_axis
    assert axis is not None  # `_frame_cost` returns before for a step without one
    if not _moves(caption, axis):
        return False
    if spec.direction and axis is MotionTag.Z:
        dz = _DZ.search(caption)
        return dz is not None and math.copysign(1, float(dz["dz"])) == spec.direction
    return not spec.direction or axis is not MotionTag.RZ  # captions sign only dz among the axes


def _frame_cost(caption: str, spec: PrimitiveSpec | None) -> float:
    """How badly a frame contradicts a step, read as a careful VLM reads the caption.

    Motion step: 0 when the motion tag fits its signature alone; 0.5 when idle, when it fits
    but another translation (rotation) axis moves too, or when its own axis moves under another
    leading one (a diagonal approach is tagged -z and mixes xy in); 1 when it contradicts;
    2 on a frame where the gripper opens or closes, which is a gripper step's. Gripper step: 0
    on its own transition or when idle; 1 when only the wrist turns (contact jitter, as likely
    the motion step's beside it, so the earlier step takes it); 2 when the arm translates,
    which a gripper step never does."""
    dom, grip = _DOM.search(caption), _GRIP.search(caption)
    if spec is None or dom is None:
        return 0.5
    tag = _TAGS[dom["axis"]]
    if spec.gripper_event != GripperEvent.NONE:
        if (grip and grip["event"] == spec.gripper_event.value) or tag == MotionTag.IDLE:
            return 0.0
        return 2.0 if _moves(caption, MotionTag.XY) or _moves(caption, MotionTag.Z) else 1.0
    if grip:
        return 2.0
    if spec.dominant_axis is None or tag == MotionTag.IDLE:
        return 0.5
    sign = {"+": 1, "-": -1}.get(dom["sign"], 0)
    if tag == spec.dominant_axis and (spec.direction == 0 or sign in (0, spec.direction)):
        return 0.5 if any(_moves(caption, a) for a in _KIN[tag] if a is not tag) else 0.0
    return 0.5 if _own_axis_moves(caption, spec) else 1.0


def _changes(captions: Sequence[str]) -> list[int]:
    """Lines where the motion tag (with its sign) changes or the gripper moves: where a reader
    could put a boundary."""
    tags = [(m[0] if (m := _DOM.search(c)) else "", bool(_GRIP.search(c))) for c in captions]
    return [k for k in range(1, len(tags)) if tags[k][1] or tags[k][0] != tags[k - 1][0]]


def _increasing(bounds: list[int], n: int) -> list[int]:
    """Strictly increasing, inside 1..n-1, each moved as little as needed (n > len(bounds))."""
    out: list[int] = []
    for j, b in enumerate(bounds):
        out.append(min(max(b, out[-1] + 1 if out else 1), n - len(bounds) + j))
    return out


def _align(specs: list[PrimitiveSpec | None], captions: Sequence[str]) -> list[int]:
    """Monotone assignment of frames to steps (>= 1 frame each) minimizing total cost; a frame
    that fits two steps equally (idle, mixed) goes to the earlier one."""
    n_s, n_f = len(specs), len(captions)
    inf = float("inf")
    cost = [[_frame_cost(c, s) + 1e-3 * si for c in captions] for si, s in enumerate(specs)]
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


def _round(est: float, q: float, true: float) -> float:
    """Models answer in round numbers (multiples of `q`; 0 = exact), never 0 for a motion."""
    return est if q <= 0.0 else round(est / q) * q or math.copysign(q, est or true or 1.0)
