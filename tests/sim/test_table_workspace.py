"""Position predicates against the table, and a task's own workspace box, on the real MuJoCo
scene."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from insight.config import PresetError
from insight.robots.safety import SafetyLimits
from insight.sim import make_env
from insight.sim.tasks.predicates import evaluate

TASK = """
name: edge
instruction: push the block to the table edge
kind: base
objects:
  block: {builder: block, place: {x: [0.0, 0.0], y: [0.0, 0.0]}}
success: {beyond_edge: {object: block, edge: +x, margin: -0.05}}
plan:
  - label: lift upward
    dominant_axis: z
    direction: 1
    done: {tcp_above: {z: 0.25}}
    script: {move: {delta: [0, 0, 0.05]}}
"""
BOX = "workspace: {min: [-0.2, -0.2, 0.01], max: [0.2, 0.25, 0.3]}\n"


def _put(env, pos) -> None:
    adr = env.model.joint("block_free").qposadr[0]
    env.data.qpos[adr : adr + 3] = pos
    env.data.qvel[:] = 0.0
    mujoco.mj_forward(env.model, env.data)


def _holds(env, name: str, **params) -> bool:
    return evaluate({name: {"object": "block", **params}}, env)


def test_position_predicates_against_the_table(tmp_path):
    (tmp_path / "edge.yaml").write_text(TASK)
    env = make_env(tmp_path / "edge.yaml", cameras=())
    env.reset(0)
    # resting in the middle of the table (top face at z=0, edges at +-0.5 m)
    assert not _holds(env, "off_table") and not _holds(env, "beyond_edge", edge="+x")
    assert _holds(env, "object_below", height=0.05) and not _holds(env, "object_below", height=0.0)
    assert not env.is_success()
    _put(env, env.body_pose("block")[0] + [0.47, 0.0, 0.0])  # on the table, 3 cm from the +x edge
    assert (
        env.is_success()
        and not _holds(env, "off_table")
        and not _holds(env, "beyond_edge", edge="-y")
    )
    _put(env, [0.56, -0.1, 0.05])  # past the edge: physics drops it
    for _ in range(10):
        env.step(np.zeros(7))
    x, y, z = env.body_pose("block")[0]
    assert x > 0.5 and z < -0.1
    assert _holds(env, "off_table") and _holds(env, "beyond_edge", edge="+x")
    assert not _holds(env, "beyond_edge", edge="-x") and not _holds(env, "off_table", margin=0.2)
    assert _holds(env, "object_below", height=0.0)
    with pytest.raises(ValueError, match=r"edge must be one of \+x, -x, \+y, -y, got 'x'"):
        _holds(env, "beyond_edge", edge="x")


def test_task_workspace_is_what_the_env_clips_to(tmp_path):
    path = tmp_path / "edge.yaml"
    path.write_text(TASK + BOX)
    env = make_env(path, cameras=())
    assert env.limits.box_min == (-0.2, -0.2, 0.01) and env.limits.box_max == (0.2, 0.25, 0.3)
    reasons = []
    for _ in range(30):  # push +x at the speed cap: the robot's box (0.3) would allow more
        reasons += env.step(np.array([1.0, 0, 0, 0, 0, 0, 0])).info["clip_reasons"]
    assert env.tcp_pose()[0][0] == pytest.approx(0.2, abs=0.005)
    assert any("outside workspace box" in r for r in reasons)
    assert (
        make_env(tmp_path / "edge.yaml", cameras=()).limits.max_speed_m_s
        == env.limits.max_speed_m_s
    )


@pytest.mark.parametrize(
    ("box", "message"),
    [
        (
            "{min: [-0.2, -0.2, 0.0], max: [0.2, 0.2, 0.3]}",
            r"edge.yaml: field workspace.min: z 0.0 is outside the robot's box",
        ),
        (
            "{min: [-0.2, -0.2, 0.01], max: [0.35, 0.2, 0.3]}",
            r"edge.yaml: field workspace.max: x 0.35 is outside",
        ),
        (
            "{min: [-0.2, -0.2, 0.01], max: [0.2, 0.2, 0.2]}",
            r"edge.yaml: field workspace: the home position .* must lie",
        ),
    ],
)
def test_task_workspace_outside_the_robot_box_names_file_and_field(tmp_path, box, message):
    path = tmp_path / "edge.yaml"
    path.write_text(TASK + f"workspace: {box}\n")
    with pytest.raises(PresetError, match=message):
        make_env(path, cameras=())


def test_task_workspace_checked_against_the_robot_given(tmp_path):
    path = tmp_path / "edge.yaml"
    path.write_text(TASK + BOX)
    narrow = SafetyLimits(
        box_min=(-0.1, -0.1, 0.0),
        box_max=(0.1, 0.1, 0.4),
        max_speed_m_s=0.3,
        max_rot_speed_rad_s=2.5,
    )
    with pytest.raises(
        PresetError, match=r"field workspace.min: x -0.2 is outside the robot's box \(min"
    ):
        make_env(path, cameras=(), limits=narrow)
    path.write_text(TASK + "workspace: {min: [0.2, -0.2, 0.01], max: [0.1, 0.2, 0.3]}\n")
    with pytest.raises(PresetError, match=r"edge.yaml: field workspace: .*must be below max"):
        make_env(path, cameras=())
