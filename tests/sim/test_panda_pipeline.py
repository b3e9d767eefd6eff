"""The Panda arm (`sim-panda`) goes through the pipeline: its skill preset resolves to a base of
its own, and demos recorded on it name it."""

from __future__ import annotations

import pytest
from mcap.reader import make_reader
from typer.testing import CliRunner

from insight.acquisition.skill import load_skill
from insight.cli.main import app
from insight.flows.bootstrap import demo_robot, require_base
from insight.storage import StoreError, open_store


def _meta(path) -> dict[str, str]:
    with open(path, "rb") as f:
        return {m.name: m.metadata for m in make_reader(f).iter_metadata()}["insight"]


def test_arm_preset_resolves_to_its_own_base(tmp_path):
    arm, gripper = load_skill("drawer_close-panda"), load_skill("drawer_close")
    assert (arm.task, arm.base_tasks, arm.robot) == ("drawer_close", ["drawer_open"], "sim-panda")
    assert arm.base_dataset_name == "drawer_open-panda-primitives"
    assert arm.base_checkpoint_name == "drawer_open-panda-primitives-policy"
    assert arm.base_dataset_name != gripper.base_dataset_name
    assert arm.completion_check == gripper.completion_check
    assert demo_robot(arm) == ("sim-panda", 64, 64)
    assert demo_robot(gripper) == ("sim", 64, 64)
    with pytest.raises(
        StoreError, match=r"drawer_open-panda-primitives.*bootstrap/drawer_close-panda"
    ):
        require_base(open_store(tmp_path / "store"), arm)


def test_scripted_demos_need_a_sim_robot():
    with pytest.raises(ValueError, match="scripted demos need a sim robot"):
        demo_robot(load_skill("drawer_close", robot="xarm"))


def test_cli_record_on_the_arm_names_it(tmp_path):
    out = tmp_path / "demos"
    args = ["sim", "record", "--task", "drawer_open", "--episodes", "1", "--out", str(out)]
    res = CliRunner().invoke(app, [*args, "--robot", "sim-panda", "--seed", "3"])
    assert res.exit_code == 0, res.output
    (path,) = out.glob("*.mcap")
    meta = _meta(path)
    assert (meta["robot"], meta["task_name"], meta["seed"]) == ("sim-panda", "drawer_open", "3")
    res = CliRunner().invoke(app, [*args, "--robot", "panda"])
    assert (
        res.exit_code != 0
        and "sim robot must be one of sim, sim-gripper, sim-panda, sim-xarm7" in (res.output)
    )
