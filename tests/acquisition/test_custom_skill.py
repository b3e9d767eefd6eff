"""Tasks and a skill defined outside the package, through the config search path, from the CLI:
a custom base task recorded, ingested, segmented and trained on, then a custom acquisition task
acquired on top of it by the flywheel."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest
import yaml
from typer.testing import CliRunner

from insight.cli.main import app
from tests.acquisition.conftest import ROOT, vlm_file
from tests.sim.test_config_path import LIFT


def _config_dir(tmp_path):
    """`tasks/lift_block.yaml` (a base task: reach, grasp, lift), `tasks/lift_turn.yaml` (lift,
    then flip's rotation as the one new primitive), `skills/lift_turn.yaml` (tiny budgets; an
    oracle that accepts everything) and the same skill on a robot rendering 224x224."""
    d = tmp_path / "my-configs"
    (d / "tasks").mkdir(parents=True)
    (d / "skills").mkdir()
    (d / "tasks" / "lift_block.yaml").write_text(LIFT)
    flip = yaml.safe_load((ROOT / "configs" / "tasks" / "flip.yaml").read_text())
    turn = yaml.safe_load(LIFT)
    turn.update(
        name="lift_turn",
        kind="acquisition",
        instruction="lift the red block and turn it peg up",
        success={"axis_up": {"object": "block", "axis": [0, 0, 1], "max_deg": 20}},
    )
    turn["plan"].append(next(s for s in flip["plan"] if s["label"] == "rotate the block upright"))
    (d / "tasks" / "lift_turn.yaml").write_text(yaml.safe_dump(turn))
    skill = {
        "name": "lift_turn",
        "task": "lift_turn",
        "base_tasks": ["lift_block"],
        "target_successes": 1,
        "max_trials": 1,
        "eval_episodes": 1,
        "retention_episodes": 1,
        "retrain_steps": 2,
        "max_primitive_steps": 5,
        "vlm": vlm_file(tmp_path, oracle_false_positive_rate=1.0),
    }
    (d / "skills" / "lift_turn.yaml").write_text(yaml.safe_dump(skill))
    (d / "robot").mkdir()
    (d / "robot" / "sim-224.yaml").write_text("type: sim\ncamera: 224x224\n")
    skill.update(name="lift_turn_224", robot="sim-224")
    (d / "skills" / "lift_turn_224.yaml").write_text(yaml.safe_dump(skill))
    return d


def _insight(*args: str) -> subprocess.CompletedProcess:
    """`insight ARGS` as a user runs it, its flows on the test harness's Prefect server."""
    from prefect.settings import PREFECT_API_URL

    env = {**os.environ, "PREFECT_API_URL": str(PREFECT_API_URL.value())}
    env.pop("INSIGHT_CONFIG_PATH", None)
    code = "import sys; from insight.cli.main import main; sys.argv[0] = 'insight'; main()"
    return subprocess.run(
        [sys.executable, "-c", code, *args], env=env, capture_output=True, text=True, timeout=600
    )


def _ok(res):
    assert res.exit_code == 0, res.output


def test_custom_tasks_and_skill_go_from_record_to_flywheel(tmp_path, tmp_store, prefect_harness):
    d = _config_dir(tmp_path)
    demos, store = tmp_path / "demos", str(tmp_store.root)
    cli = CliRunner()
    dirs = ["--config-dir", str(d)]
    record = ["sim", "record", "--task", "lift_block", "--episodes", "2", "--out", str(demos)]
    _ok(cli.invoke(app, [*dirs, *record]))  # the sim robot's 64x64
    _ok(cli.invoke(app, ["ingest", str(demos), "--dataset", "lift-demos", "--no-prefect"]))
    segment = ["segment", "lift-demos", "--out", "lift_block-primitives", "--no-prefect"]
    _ok(cli.invoke(app, [*dirs, *segment]))
    _ok(cli.invoke(app, ["train", "lift_block-primitives", "--steps", "2", "--no-prefect"]))

    args = ["flywheel", "lift_turn", "--store", store]
    lost = _insight(*args)  # not on the search path: a one-line error naming the preset
    assert lost.returncode == 2 and "unknown skill preset 'lift_turn'" in lost.stderr, lost.stderr

    other = _insight(*dirs, "flywheel", "lift_turn_224", "--store", store)
    assert other.returncode == 2 and "renders 224x224" in other.stderr, other.stderr  # no trial

    res = _insight(*dirs, *args)  # the base is found by the skill's base_tasks
    assert res.returncode == 0, res.stderr[-3000:]
    assert tmp_store.lineage("lift_turn-acquired").extra["labels"] == ["rotate the block upright"]
    parents = {str(p) for p in tmp_store.lineage("lift_turn-train").parents}
    assert parents == {
        str(tmp_store.resolve("lift_block-primitives")),
        str(tmp_store.resolve("lift_turn-acquired")),
    }
    assert tmp_store.versions("lift_turn-policy")
    report = (tmp_store.path("lift_turn-report") / "report.md").read_text()
    assert "end-to-end success (lift_turn, 1 held-out seeds" in report
    assert "retention (lift_block, 1 seeds" in report
    # each funnel row says how its step ended (one episode: one reason, count 1)
    assert re.search(r"^\| rotate the block upright \|.* \| [a-z_]+ 1 \|$", report, re.M), report


def test_a_checked_gap_that_names_no_step_is_a_clear_error(tmp_path):
    from insight.acquisition.skill import load_skill

    path = tmp_path / "pour_typo.yaml"
    path.write_text(
        yaml.safe_dump(
            {
                "name": "pour_typo",
                "task": "pour",
                "base_tasks": ["bottle_pick_place_top"],
                "checked_gaps": ["tilt the bottel back"],
            }
        )
    )
    with pytest.raises(
        ValueError, match=r"checked_gaps \['tilt the bottel back'\] start no step of task 'pour'"
    ):
        load_skill(str(path))
    assert load_skill("pour").checked_gaps == ["tilt bottle back"]
