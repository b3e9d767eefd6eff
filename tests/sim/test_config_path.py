"""A task defined outside the package, found through the config search path by every command."""

from __future__ import annotations

import os

import pytest
from typer.testing import CliRunner

from insight.cli.main import app
from insight.config import PresetError, config_dirs, load_preset
from insight.settings import CONFIG_PATH_ENV

LIFT = """
name: lift_block
instruction: pick up the red block and hold it above the table
kind: base
objects:
  block:
    builder: block
    place: {x: [-0.05, 0.05], y: [-0.05, 0.05], yaw: [-0.5, 0.5], side: true}
success: {lifted: {object: block, height: 0.05}}
plan:
  - label: move gripper to the block
    dominant_axis: xy
    done: {near: {site: block, tol: 0.01}}
    script: {reach: {site: block, align: block}}
  - label: close gripper
    gripper_event: close
    done: {gripper_closed: {}}
    script: {gripper: {close: true}}
  - label: lift upward
    dominant_axis: z
    direction: 1
    done: {lifted: {object: block, height: 0.05}}
    script: {move: {delta: [0, 0, 0.1]}}
"""


@pytest.fixture
def config_dir(tmp_path):
    d = tmp_path / "my-configs"
    (d / "tasks").mkdir(parents=True)
    (d / "tasks" / "lift_block.yaml").write_text(LIFT)
    return d


def _ok(res):
    assert res.exit_code == 0, res.output
    return res.output


def test_custom_task_records_ingests_segments_and_is_listed(
    config_dir, tmp_path, tmp_store, monkeypatch
):
    runner = CliRunner()
    demos = tmp_path / "demos"
    monkeypatch.setenv(CONFIG_PATH_ENV, str(config_dir))
    listed = _ok(runner.invoke(app, ["sim", "tasks"]))
    assert "lift_block" in listed and "(packaged)" in listed
    _ok(
        runner.invoke(
            app,
            [
                "sim",
                "record",
                "--task",
                "lift_block",
                "--episodes",
                "2",
                "--out",
                str(demos),
                "--width",
                "32",
                "--height",
                "32",
            ],
        )
    )
    _ok(runner.invoke(app, ["ingest", str(demos), "--dataset", "lift-demos", "--no-prefect"]))

    monkeypatch.delenv(CONFIG_PATH_ENV)  # the bug: segmentation looked only in configs/tasks
    lost = runner.invoke(app, ["segment", "lift-demos", "--out", "lift-prims", "--no-prefect"])
    assert lost.exit_code == 2 and "no known task for instruction" in lost.output

    _ok(
        runner.invoke(
            app,
            [
                "--config-dir",
                str(config_dir),
                "segment",
                "lift-demos",
                "--out",
                "lift-prims",
                "--no-prefect",
            ],
        )
    )
    rec = tmp_store.lineage("lift-prims")
    assert rec.num_episodes == 2 * 3 and rec.extra["segments"] == 6
    tasks = set(tmp_store.open_dataset("lift-prims").meta.tasks.index)
    assert tasks == {"move gripper to the block", "close gripper", "lift upward"}


def test_search_path_order_listing_and_errors(config_dir, tmp_path, monkeypatch):
    from insight.sim.tasks.registry import load_task_spec, spec_for_instruction, task_files

    first = tmp_path / "first"
    (first / "tasks").mkdir(parents=True)
    (first / "tasks" / "lift_block.yaml").write_text(LIFT.replace("hold it above", "raise it over"))
    (first / "ingest").mkdir()
    (first / "ingest" / "rig.yaml").write_text("fps: 10\n")
    monkeypatch.setenv(CONFIG_PATH_ENV, os.pathsep.join([str(first), str(config_dir)]))
    assert config_dirs()[:2] == [first.resolve(), config_dir.resolve()]
    files = task_files()
    assert (
        files["lift_block"] == first.resolve() / "tasks" / "lift_block.yaml"
    )  # the first dir wins
    assert files["pick_place"].parent.parent == config_dirs()[-1]  # the packaged ones stay
    assert load_preset("ingest", "rig") == {"fps": 10}
    pick = (config_dirs()[-1] / "tasks" / "pick_place.yaml").read_text()
    (first / "tasks" / "my_pick.yaml").write_text(pick.replace("name: pick_place", "name: my_pick"))
    assert (
        spec_for_instruction(load_task_spec("pick_place").instruction).name == "my_pick"
    )  # first on the path
    with pytest.raises(
        PresetError,
        match=rf"unknown ingest preset 'rgi' .*searched {first.resolve()}/ingest.*"
        r"did you mean 'rig'",
    ):
        load_preset("ingest", "rgi")
    res = CliRunner().invoke(app, ["--config-dir", str(tmp_path / "nope"), "sim", "tasks"])
    assert res.exit_code == 2 and "Invalid value for '--config-dir'" in res.output
