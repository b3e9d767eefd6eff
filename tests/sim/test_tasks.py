"""Every YAML task: scripted demo/oracle succeeds, start state is not already a success,
grounding predicates and gap motions agree with the physics, and bad YAML fails clearly."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from insight.config import PresetError
from insight.sim import list_tasks, load_task_spec, make_env, spec_for_instruction
from insight.sim.scripted import run_demo, run_oracle, run_scripted

CONFIGS = Path(__file__).resolve().parents[2] / "configs" / "tasks"

TASKS = list_tasks()


@pytest.mark.parametrize("task", TASKS)
def test_scripted_rollout_succeeds(task):
    env = make_env(task, cameras=())
    for seed in (1, 2):
        env.reset(seed)
        assert not env.is_success(), f"{task} seed {seed} starts solved"
        r = run_scripted(env, seed)
        assert r.success, f"{task} seed {seed} failed"
        assert [s.label for s in r.segments] == load_task_spec(task).labels()
        assert r.segments[-1].end_frame == r.num_frames


def test_acquisition_tasks_have_no_demo_without_gap_execution():
    env = make_env("flip", cameras=())
    r = run_demo(env, 1)  # no script for the gap: the demo runner falls back to the gap motion
    assert r.success


def test_flip_gap_motion_is_a_quarter_turn_about_gripper_y():
    env = make_env("flip", cameras=())
    r = run_oracle(env, 4)
    assert r.success and env.is_primitive_done("rotate the block upright")
    env.reset(4)
    drv_labels = [s.label for s in env.task.plan]
    assert "rotate the block upright" in drv_labels
    # after a demo-style grasp and lift, the true gap is +-90 degrees about dry
    from insight.sim.scripted import _Driver
    from insight.sim.tasks.scripts import SCRIPTS, Style

    drv = _Driver(env, None, np.random.default_rng(0), Style())
    for step in env.task.plan[:3]:
        ((name, params),) = step.script.items()
        for wp in SCRIPTS[name](env, drv.rng, drv.style, **params):
            drv.follow(wp)
    g = env.gap_motion("rotate the block upright")
    assert g.axis == "dry" and abs(abs(g.magnitude) - math.pi / 2) < 0.15
    assert not env.is_primitive_done("rotate the block upright")


def test_drawer_close_gap_and_predicates():
    env = make_env("drawer_close", cameras=())
    env.reset(5)
    q = env.joint_q("cabinet_slide")
    assert 0.1 <= q <= 0.14
    g = env.gap_motion("push the drawer closed")
    # the drawer's travel plus 4 cm: open fingers meet the bar ~3 cm into the push
    assert g.axis == "dy" and g.magnitude == pytest.approx(q + 0.04, abs=1e-3)
    assert not env.is_primitive_done("move gripper to the drawer handle")
    assert not env.is_primitive_done("push the drawer closed")
    run_oracle(env, 5)
    assert env.is_primitive_done("push the drawer closed") and env.is_success()


def test_pick_place_primitive_done_sequence():
    env = make_env("pick_place", cameras=())
    done_at_end = {}
    r = run_demo(env, 6, on_step=None)
    for label in load_task_spec("pick_place").labels():
        done_at_end[label] = env.is_primitive_done(label)
    assert r.success
    assert done_at_end["open gripper"] and done_at_end["lower gripper"]
    assert not done_at_end["lift upward"]  # the block is back down
    with pytest.raises(ValueError, match="no primitive"):
        env.is_primitive_done("juggle")
    with pytest.raises(ValueError, match="no gap motion"):
        env.gap_motion("lift upward")


def test_gripper_open_means_commanded_open_and_released():
    """A learned "open gripper" commands ~0.15, not 0: that releases a held block and counts;
    fingers still on their way out, or a close command, do not."""
    from insight.sim.tasks.predicates import gripper_open

    env = make_env("pick_place", cameras=())
    env.reset(0)
    assert gripper_open(env)  # reset leaves it open
    for _ in range(10):
        env.step(np.array([0, 0, 0, 0, 0, 0, 1.0]))  # closed on nothing
    assert not gripper_open(env)
    env.step(np.array([0, 0, 0, 0, 0, 0, 0.15]))
    assert env.gripper_state() > 0.2 and not gripper_open(env)  # commanded, not there yet
    for _ in range(10):
        env.step(np.array([0, 0, 0, 0, 0, 0, 0.15]))
    assert gripper_open(env) and env.gripper_state() == pytest.approx(0.15, abs=0.03)
    env.step(np.array([0, 0, 0, 0, 0, 0, 0.3]))
    assert not gripper_open(env)


def test_spec_lookup():
    spec = load_task_spec("flip")
    assert spec.labels()[3] == "rotate the block upright"
    assert spec_for_instruction("Flip the red block so that its peg faces up.") == spec
    assert spec_for_instruction("bake a cake") is None


def test_unknown_task_suggests_close_name():
    with pytest.raises(PresetError, match="did you mean 'drawer_open'"):
        make_env("drawer_opn")


CUSTOM = """
name: nudge
instruction: push the block onto the target
kind: acquisition
objects:
  block: {builder: block, place: {x: [-0.015, 0.015], y: [-0.02, 0.0]}}
  target: {builder: target, place: {x: [0.0, 0.0], y: [0.1, 0.1]}}
success: {object_at: {object: block, target: target, tol: 0.03}}
plan:
  - label: move gripper behind the block
    dominant_axis: xy
    done: {near: {site: block, offset: [0, -0.045, 0.0], tol: 0.01}}
    script: {reach: {site: block, offset: [0, -0.045, 0.0], grip: 1.0}}
  - label: push the block forward
    dominant_axis: xy
    direction: 1
    gap: {translate_past: {site: target, axis: dy, half_extent: -0.032, extra: 0.0}}
"""


def test_custom_yaml_task_runs(tmp_path):
    path = tmp_path / "nudge.yaml"
    path.write_text(CUSTOM)
    env = make_env(path, cameras=())
    assert env.task_spec().labels() == ["move gripper behind the block", "push the block forward"]
    r = run_scripted(env, 0)
    assert r.success, env.privileged()


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            ("builder: block, place", "builder: brick, place"),
            r"nudge.yaml: field objects.block.builder: .*unknown object builder 'brick'",
        ),
        (
            ("object_at:", "object_near:"),
            r"nudge.yaml: field success: .*unknown predicate 'object_near'",
        ),
        (
            ("translate_past", "teleport"),
            r"nudge.yaml: field plan.1: .*unknown gap motion 'teleport'",
        ),
        (("kind: acquisition", "kind: fancy"), r"nudge.yaml: field kind:"),
        (("name: nudge", "name: other"), r"nudge.yaml: field name: 'other' must match"),
        (("plan:", "plan: [\n"), r"nudge.yaml: invalid YAML"),
    ],
)
def test_bad_yaml_names_file_and_field(tmp_path, edit, message):
    path = tmp_path / "nudge.yaml"
    path.write_text(CUSTOM.replace(*edit))
    with pytest.raises(PresetError, match=message):
        make_env(path, cameras=())


@pytest.mark.parametrize("task", ["flip", "drawer_close", "pick_place"])
def test_margins_agree_with_the_predicates_and_grow_away_from_the_threshold(task):
    """The fallible VLM's judgement margins: the sign is the predicate's truth, before and after the
    scripted solution; the solved state is clearly inside (>= 1 unit), the start clearly outside."""
    env = make_env(task, width=32, height=32)
    try:
        env.reset(3)
        start = env.success_margin()
        assert not env.is_success() and start <= -1.0
        roll = run_scripted(env, 3)
        assert roll.success and env.is_success() and env.success_margin() >= 1.0
        for step in env.task_spec().plan:
            m = env.primitive_margin(step.label)
            assert (m > 0) == env.is_primitive_done(step.label) or m == 0, (step.label, m)
    finally:
        env.close()


def _play(env, drv, steps) -> None:
    from insight.sim.tasks.scripts import SCRIPTS

    for step in steps:
        ((name, params),) = step.script.items()
        for wp in SCRIPTS[name](env, drv.rng, drv.style, **params):
            drv.follow(wp)


def _play_scripts_until(env, seed: int, label: str):
    """Reset and play the plan's scripted steps before `label`; returns the driver."""
    from insight.sim.scripted import _Driver
    from insight.sim.tasks.scripts import Style

    env.reset(seed)
    drv = _Driver(env, None, np.random.default_rng([seed, 7]), Style())
    labels = [s.label for s in env.task.plan]
    _play(env, drv, env.task.plan[: labels.index(label)])
    return drv


def _after(env, label: str):
    labels = [s.label for s in env.task.plan]
    return env.task.plan[labels.index(label) + 1 :]


FORWARD, UPRIGHT = "tilt bottle forward to pour", "tilt bottle back upright"


@pytest.mark.parametrize("task", ["pour", "twist_then_pour"])
def test_pour_tilts_are_pitches_about_gripper_y_and_pour_the_beans(task):
    """As the paper pours (its example: dry, 110 deg): side grasp, then a pitch about the
    gripper's local y that tips the mouth over the bowl; never drz (the twist's axis)."""
    from insight import rotations

    env = make_env(task, cameras=())
    spec = {s.label: s for s in env.task.plan}
    assert next(iter(spec[FORWARD].gap.values()))["about"] == "dry"
    assert next(iter(spec[UPRIGHT].gap.values()))["about"] == "dry"
    if task != "pour":
        return  # the same steps (checked above); the physics is exercised on pour
    drv = _play_scripts_until(env, 3, FORWARD)
    assert env.is_primitive_done("move gripper to the side of the bowl")
    g = env.gap_motion(FORWARD)
    assert g.axis == "dry" and 100 <= abs(math.degrees(g.magnitude)) <= 130
    pitch_axis = rotations.quat_to_mat(env.tcp_pose()[1])[:, 1]  # gripper y in the world
    to_bowl = env.site_pos("bowl") - env.body_pose("bottle")[0]
    # horizontal and square to the way to the bowl: the tilt swings the mouth towards it
    assert abs(pitch_axis[2]) < 0.1
    assert abs(pitch_axis[:2] @ to_bowl[:2]) < 0.2 * np.linalg.norm(to_bowl[:2])
    assert not env.is_primitive_done(FORWARD)
    drv.single_axis(g, 1.0)
    for _ in range(6):  # let the last beans land
        drv.act(np.array([0, 0, 0, 0, 0, 0, 1.0]))
    assert env.is_primitive_done(FORWARD)  # >= 60% of the beans in the bowl
    up = env.gap_motion(UPRIGHT)
    assert up.axis == "dry" and np.sign(up.magnitude) == -np.sign(g.magnitude)
    drv.single_axis(up, 1.0)
    assert env.is_primitive_done(UPRIGHT)
    _play(env, drv, _after(env, UPRIGHT))
    assert env.is_success()


def test_the_papers_pour_answer_works_through_the_gap_controller():
    """The paper's logged proposal (dry, 110 deg, signed towards the bowl), run by the trial's
    single-axis controller, then the true upright tilt and the rest of the plan: a success."""
    from insight.acquisition.controller import execute_gap
    from insight.schemas import GapProposal

    env = make_env("pour", cameras=())
    drv = _play_scripts_until(env, 5, FORWARD)
    sign = np.sign(env.gap_motion(FORWARD).magnitude)
    paper = GapProposal(axis="dry", signed_magnitude_deg=sign * 110.0)
    execute_gap(env, FORWARD, paper, env.observe(), limits=env.limits)
    upright = GapProposal(
        axis="dry", signed_magnitude_deg=math.degrees(env.gap_motion(UPRIGHT).magnitude)
    )
    execute_gap(env, UPRIGHT, upright, env.observe(), limits=env.limits)
    assert env.is_primitive_done(UPRIGHT)
    _play(env, drv, _after(env, UPRIGHT))
    assert env.is_success()


def test_pour_needs_the_tilt():
    """Set down beside the bowl untipped, the bottle keeps its beans (the put-down once dropped
    it on the bowl's rim, which poured them with no tilt at all)."""
    env = make_env("pour", cameras=())
    drv = _play_scripts_until(env, 2, FORWARD)
    _play(env, drv, _after(env, UPRIGHT))
    assert env.is_primitive_done("open gripper") and not env.is_success()
    env.home()
    assert not env.is_success()


@pytest.mark.parametrize("task", ["twist", "twist_then_pour"])
def test_lift_checks_read_the_cap_which_is_no_task_object(task):
    """'lift upward' of a cap is judged from where the cap sat at reset (it raised KeyError)."""
    env = make_env(task, cameras=())
    try:
        env.reset(1)
        assert not env.is_primitive_done("lift upward")
        seen = []
        run_oracle(
            env, 1, on_step=lambda obs, action: seen.append(env.is_primitive_done("lift upward"))
        )
        assert any(seen)  # true while the cap (twist) or the bottle (pour part) is up
    finally:
        env.close()


def test_a_label_repeated_with_two_done_checks_is_rejected(tmp_path):
    from insight.sim.tasks.config import TaskConfig

    spec = yaml.safe_load((CONFIGS / "twist_then_pour.yaml").read_text())
    lifts = [s for s in spec["plan"] if s["label"] == "lift upward"]
    lifts[1]["done"] = {"lifted": {"object": "bottle", "height": 0.05}}
    with pytest.raises(ValueError, match="'lift upward' appears twice with different done checks"):
        TaskConfig.model_validate(spec)


def test_twisting_the_cap_does_not_spin_the_bottle_on_the_table():
    """The bottle's base has torsional friction on the table (condim 4): without it the bottle,
    resting on one contact point, turned with the cap (29 deg on seed 5) and the thread got less
    of the twist; a learned twist that grasped low on the cap spun the whole bottle."""
    from insight import rotations

    env = make_env("twist", cameras=())
    try:
        for seed in range(6):
            yaws: list[float] = []
            run_oracle(
                env,
                seed,
                on_step=lambda obs, a, yaws=yaws: yaws.append(
                    rotations.euler_xyz(env.body_pose("bottle")[1])[2]
                ),
            )
            turned = abs(rotations.wrap_angle(yaws[-1] - yaws[0]))
            assert math.degrees(turned) < 5.0, (seed, math.degrees(turned))
    finally:
        env.close()


@pytest.mark.parametrize("miss_mm", [-6, 0, 6])
def test_the_top_grasp_unscrews_the_cap_from_a_centimetre_either_side_of_its_target(miss_mm):
    """The twist's grasp point sits in the cap's upper half (objects.CAP_GRIP_Z): a learned
    approach that ends a few mm below it still holds the cap alone. Aimed at the cap's centre,
    a grasp 3-6 mm low pressed on the rim and the bottle turned with the cap."""
    from insight.sim.scripted import _Driver
    from insight.sim.tasks.scripts import Style, gripper, reach

    env = make_env("twist", cameras=())
    try:
        for seed in range(3):
            env.reset(seed)
            env.home()
            drv = _Driver(env, None, np.random.default_rng(seed), Style())
            for wp in reach(
                env, drv.rng, drv.style, "bottle_cap_grip", offset=(0, 0, miss_mm / 1000)
            ):
                drv.follow(wp)
            drv.follow(gripper(env, drv.rng, drv.style, close=True)[0])  # closes where it is
            drv.single_axis(env.gap_motion("twist open the cap"), 1.0)
            assert env.is_primitive_done("twist open the cap"), (seed, miss_mm)
    finally:
        env.close()


@pytest.mark.parametrize("task", TASKS)
def test_each_known_steps_done_check_holds_where_its_scripted_segment_ends(task):
    """A known step's done check is what scoring, the sim VLM's completion check and the
    per-primitive funnel read: it must hold after the script of that step. (A grasp of the
    bottle's cap stops the fingers 14-20% shut; the former default, 20%, read every such grasp as
    failed.)"""
    from insight.schemas import HOME_STEP

    env = make_env(task, cameras=())
    known = {s.label for s in env.task.plan if s.gap is None and s.label != HOME_STEP}
    try:
        for seed in range(2):
            ends = {
                seg.end_frame: seg.label
                for seg in run_scripted(env, seed).segments
                if seg.label in known
            }
            failed: list[str] = []
            frame = iter(range(10**6))

            def check(obs, action, ends=ends, failed=failed, frame=frame):
                label = ends.get(next(frame))
                if label is not None and not env.is_primitive_done(label):
                    failed.append(label)

            run_scripted(env, seed, on_step=check)
            assert not failed, (seed, failed)
    finally:
        env.close()
