"""Required xarm config, make_robot dispatch, the `insight robot` CLI errors, operator hooks."""

from __future__ import annotations

import pytest
import yaml
from typer.testing import CliRunner

from insight.cli.main import app
from insight.config import load_preset
from insight.robot_factory import make_robot
from insight.robots.operator import AutoOperator, CliOperator, Operator
from insight.robots.xarm import XArmConfig, XArmEnv
from insight.schemas import OracleVerdict


@pytest.mark.parametrize(
    "key",
    ["workspace_mm", "max_tcp_speed_mm_s", "max_rot_speed_deg_s", "home_mm_deg", "ip", "cameras"],
)
def test_required_keys(config, key):
    del config[key]
    with pytest.raises(ValueError, match=rf"xarm robot config: {key}: Field required"):
        XArmConfig.parse(config)


@pytest.mark.parametrize(
    "edit, message",
    [
        (
            lambda c: c.update(max_tcp_speed_mm_s=0),
            "max_tcp_speed_mm_s: Input should be greater than 0",
        ),
        (lambda c: c["workspace_mm"].update(min=[600, -250, 30]), "must be below max"),
        (
            lambda c: c.update(home_mm_deg=[700, 0, 250, 180, 0, 0]),
            "home_mm_deg position .* is outside",
        ),
        (lambda c: c["cameras"].pop("wrist"), "missing: wrist"),
        (lambda c: c.update(speed_limit="off"), "speed_limit: Extra inputs are not permitted"),
    ],
)
def test_invalid_config(config, edit, message):
    edit(config)
    with pytest.raises(ValueError, match=message):
        XArmConfig.parse(config)


def test_shipped_xarm_preset_is_valid():
    cfg = XArmConfig.parse(load_preset("robot", "xarm"))
    assert cfg.limits().max_speed_m_s == pytest.approx(0.1)
    assert load_preset("robot", "sim")["type"] == "sim"


def test_make_robot_xarm_uses_injected_backend(config, arm, cams, clock):
    env = make_robot(
        config, api_factory=arm.factory, camera_factory=cams, clock=clock.time, sleep=clock.sleep
    )
    try:
        assert isinstance(env, XArmEnv) and env.control_hz == 20
    finally:
        env.close()
    assert not arm.connected


def test_make_robot_unknown_type():
    with pytest.raises(
        ValueError,
        match="robot.type must be one of sim, sim-gripper, sim-panda, sim-xarm7, xarm, got 'ur5'",
    ):
        make_robot({"type": "ur5"})


def test_cli_reports_missing_safety_config_before_connecting(config, tmp_path):
    del config["workspace_mm"]
    path = tmp_path / "cell.yaml"
    path.write_text(yaml.safe_dump(config))
    res = CliRunner().invoke(app, ["robot", "check", "--config", str(path)])
    assert res.exit_code == 2
    assert "workspace_mm: Field required" in res.output


def test_cli_rejects_sim_config_for_robot_commands():
    res = CliRunner().invoke(app, ["robot", "record", "--task", "pour", "--config", "sim"])
    assert res.exit_code == 2 and "need type: xarm" in res.output


def test_auto_operator():
    op = AutoOperator()
    assert isinstance(op, Operator)
    assert op.confirm_reset(3) is True
    assert op.override_verdict(OracleVerdict(completed=False)) is None


def test_cli_operator_prompts():
    answers = iter(["huh", "x", "", "f", "cap still on"])
    op = CliOperator(ask=lambda prompt: next(answers))
    assert isinstance(op, Operator)
    assert op.confirm_reset(0) is False  # "huh" re-asks, "x" marks the trial invalid
    assert op.override_verdict(OracleVerdict(completed=True)) is None
    v = op.override_verdict(OracleVerdict(completed=True, reasoning="looks open"))
    assert v == OracleVerdict(completed=False, reasoning="operator override: cap still on")


def test_make_robot_sim_preset():
    from insight.robots.base import RobotEnv

    env = make_robot("sim", task="pick_place")
    try:
        assert isinstance(env, RobotEnv) and env.control_hz == 20
        assert env.observe().images["wrist"].shape == (64, 64, 3)
    finally:
        env.close()
