"""A task's `robots` variant: what a task changes for one sim robot (the arm cannot reach or grasp
as the floating gripper does), merged in only when the task is loaded for that robot."""

from __future__ import annotations

import math

import numpy as np
import pytest

from insight import rotations
from insight.config import PresetError
from insight.sim import make_env
from insight.sim.scripted import run_scripted
from insight.sim.tasks.placement import _uniform
from insight.sim.tasks.registry import load_task_config, task_path

ARM_RANGES = [(0.96, 2.18), (-2.18, -0.96)]  # flip.yaml's block headings on the arm


def test_the_variant_changes_only_its_robots_steps():
    gripper, arm = load_task_config("scoop"), load_task_config("scoop", "panda")
    assert gripper.step("lower gripper").script == {"lower_to": {"z": 0.017, "grip": 0.0}}
    assert arm.step("lower gripper").script == {"lower_to": {"z": 0.013, "grip": 0.0}}
    assert arm.task_spec() == gripper.task_spec()  # same primitives, labels and done checks
    others = [s for s in arm.plan if s.label != "lower gripper"]
    assert others == [s for s in gripper.plan if s.label != "lower gripper"]
    pour = load_task_config("pour", "panda")
    assert pour.step("tilt bottle forward to pour").gap["tilt_toward"] == {
        "object": "bottle",
        "site": "bowl",
        "angle": 2.1,
        "about": "drz",
    }
    assert load_task_config("flip").objects["block"].place.yaw == (-3.14159, 3.14159)
    assert load_task_config("flip", "panda").objects["block"].place.yaw == ARM_RANGES


@pytest.mark.parametrize(
    "variant, message",
    [
        ("  pnada: {}\n", "unknown sim robot 'pnada'"),
        ("  panda: {plan: {lower the gripper: {script: {}}}}\n", "no step 'lower the gripper'"),
        ("  panda: {objects: {bowl: {place: {x: [0, 1]}}}}\n", "no object 'bowl'"),
        ("  panda: {plan: {lower gripper: {done: {}}}}\n", "robots"),  # only script and gap
    ],
)
def test_a_bad_variant_names_the_file(tmp_path, variant, message):
    text = task_path("scoop").read_text().split("robots:\n")[0]
    bad = tmp_path / "scoop.yaml"
    bad.write_text(text + "robots:\n" + variant)
    with pytest.raises(PresetError, match=message) as e:
        load_task_config(bad, "panda")
    assert str(bad) in str(e.value)


def test_yaw_over_a_union_of_ranges_stays_in_it_and_covers_each():
    rng = np.random.default_rng(0)
    yaws = np.array([_uniform(rng, ARM_RANGES) for _ in range(400)])
    inside = [(lo <= yaws) & (yaws <= hi) for lo, hi in ARM_RANGES]
    assert np.all(inside[0] | inside[1]) and inside[0].sum() > 150 and inside[1].sum() > 150
    assert _uniform(np.random.default_rng(3), (0.0, 1.0)) == np.random.default_rng(3).uniform(0, 1)


@pytest.fixture(scope="module")
def arm_pour():
    e = make_env("pour", robot="panda", cameras=())
    yield e
    e.close()


def test_the_arms_side_grasp_points_plus_y_and_the_pour_rolls_the_bottle(arm_pour):
    points: list[np.ndarray] = []

    def record(obs, action):
        if arm_pour.is_primitive_done("move gripper to the side of the bottle") and not points:
            points.append(rotations.quat_to_mat(arm_pour.tcp_pose()[1])[:, 2])

    assert run_scripted(arm_pour, 0, on_step=record).success
    assert points and points[0] @ np.array([0.0, 1.0, 0.0]) > math.cos(math.radians(5))


def test_on_the_arm_the_flip_blocks_peg_points_along_y():
    env = make_env("flip", robot="panda", cameras=())
    for seed in range(5):
        env.reset(seed)
        peg = rotations.quat_to_mat(env.body_pose("block")[1])[:, 2]
        assert abs(peg[1]) > math.cos(math.radians(36)), f"seed {seed}"
    env.close()


@pytest.mark.parametrize("task", ["bottle_pick_place_side", "pour", "twist_then_pour"])
def test_the_arms_keep_the_higher_side_grasp_the_gripper_takes_it_low(task):
    """The gripper's side grasp sits at `SIDE_GRIP` of the bottle's height (its tilted mouth then
    reaches over the bowl); the arms' fingers open towards the bowl, so their variants keep 0.55."""
    from insight.sim.objects import SIDE_GRIP

    heights = {}
    for robot in ("gripper", "panda", "xarm7"):
        cfg = load_task_config(task, None if robot == "gripper" else robot)
        heights[robot] = cfg.objects["bottle"].params.get("side_grip", SIDE_GRIP)
    assert heights == {"gripper": SIDE_GRIP, "panda": 0.55, "xarm7": 0.55} and SIDE_GRIP < 0.55
