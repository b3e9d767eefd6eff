"""The reserved home step on the VLM side: always offered to the planner, accepted by plan
validation without a vocabulary entry, never a skill gap, named in the real planner's prompt,
and planned by the sim backend wherever the task's YAML has it."""

from __future__ import annotations

from insight.config import CONFIG_ROOT, load_yaml
from insight.schemas import HOME_STEP, Plan, PrimitiveSpec, TaskSpec
from insight.vlm import make_vlm
from insight.vlm.base import Request
from insight.vlm.chat import _render_fields
from insight.vlm.prompting import load_prompt
from insight.vlm.validation import canonical_plan

S = PrimitiveSpec
VOCAB = ["move gripper to the block", "close gripper", "lift upward", "open gripper"]
TWO_PARTS = TaskSpec(
    name="two_parts",
    instruction="lift the block, then lift it again",
    plan=[
        S(label="move gripper to the block"),
        S(label="close gripper"),
        S(label="lift upward"),
        S(label="open gripper"),
        S(label=HOME_STEP),
        S(label="move gripper to the block"),
        S(label="close gripper"),
        S(label="lift upward"),
    ],
)


def test_validation_accepts_the_home_step_outside_the_vocabulary_and_never_as_a_gap():
    plan = Plan(primitive_sequence=["lift upward", HOME_STEP, "open gripper"])
    assert canonical_plan(plan, VOCAB).primitive_sequence == [
        "lift upward",
        HOME_STEP,
        "open gripper",
    ]
    assert canonical_plan(Plan(primitive_sequence=[HOME_STEP]), []).primitive_sequence == [
        HOME_STEP
    ]
    reworded = Plan(primitive_sequence=["Return to the home.", "lift upward"])
    assert canonical_plan(reworded, VOCAB).primitive_sequence == [HOME_STEP, "lift upward"]
    called_new = Plan(
        primitive_sequence=[HOME_STEP, "lift upward"],
        skill_gaps=[HOME_STEP],
        requires_new_primitive=True,
    )
    out = canonical_plan(called_new, VOCAB)
    assert out.skill_gaps == [] and out.requires_new_primitive is False


def test_the_planner_is_always_offered_the_home_step():
    vlm = make_vlm(
        {"type": "sim", "sim": {"seed": 0}}, task_lookup={TWO_PARTS.instruction: TWO_PARTS}.get
    )
    seen: list[Request] = []
    run = vlm._run
    vlm._run = lambda req: (seen.append(req), run(req))[1]
    plan = vlm.plan(TWO_PARTS.instruction, VOCAB)
    assert seen[0].fields["vocabulary"] == [*VOCAB, HOME_STEP]
    assert plan.primitive_sequence == TWO_PARTS.labels() and plan.skill_gaps == []
    vlm.plan(TWO_PARTS.instruction, [HOME_STEP, *VOCAB])
    assert seen[1].fields["vocabulary"] == [HOME_STEP, *VOCAB]  # offered once
    assert vlm.segment_plan(TWO_PARTS.instruction, VOCAB).skill_gaps == []  # not a new label either


def test_the_plan_prompt_names_the_home_step():
    req = Request("plan", {"instruction": "pour", "vocabulary": [*VOCAB, HOME_STEP], "context": ""})
    text = load_prompt("plan").render(**_render_fields(req))
    assert (
        f"Homing step (run by the robot itself): {HOME_STEP}" in text and f"- {HOME_STEP}" in text
    )
    assert "homing routine" in load_prompt("plan").system


def test_twist_then_pour_is_planned_with_the_home_step_between_its_parts():
    task = load_yaml(CONFIG_ROOT / "tasks" / "twist_then_pour.yaml")
    labels = [s["label"] for s in task["plan"]]
    i = labels.index(HOME_STEP)
    assert (
        labels[i - 1] == "open gripper"
        and labels[i + 1] == "move gripper to the side of the bottle"
    )
    vocab = sorted(set(labels) - {HOME_STEP})  # everything acquired: the composed plan has no gap
    plan = make_vlm({"type": "sim"}).plan(task["instruction"], vocab)
    assert plan.primitive_sequence == labels and plan.skill_gaps == []
