"""A skill and its task defined outside the package run the whole flywheel from the CLI."""

from __future__ import annotations

import os
import subprocess
import sys

import yaml

from tests.acquisition.conftest import ROOT, vlm_file


def _config_dir(tmp_path):
    """`tasks/tip_block.yaml` (flip's scene and plan under another name, instruction and
    placement) and `skills/tip.yaml` (tiny budgets; an oracle that accepts everything)."""
    d = tmp_path / "my-configs"
    (d / "tasks").mkdir(parents=True)
    (d / "skills").mkdir()
    task = yaml.safe_load((ROOT / "configs" / "tasks" / "flip.yaml").read_text())
    task.update(name="tip_block", instruction="stand the red block up on its end")
    task["objects"]["block"]["place"].update(x=[-0.05, 0.05], y=[-0.05, 0.0])
    (d / "tasks" / "tip_block.yaml").write_text(yaml.safe_dump(task))
    skill = {
        "name": "tip",
        "task": "tip_block",
        "base_tasks": ["pick_place"],
        "target_successes": 1,
        "max_trials": 1,
        "eval_episodes": 1,
        "retention_episodes": 1,
        "retrain_steps": 2,
        "max_primitive_steps": 5,
        "vlm": vlm_file(tmp_path, oracle_false_positive_rate=1.0),
    }
    (d / "skills" / "tip.yaml").write_text(yaml.safe_dump(skill))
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


def test_custom_skill_runs_the_flywheel_through_the_config_dir(
    base_store, prefect_harness, tmp_path
):
    d = _config_dir(tmp_path)
    args = ["flywheel", "tip", "--store", str(base_store.root)]
    args += ["--checkpoint", "pick_place-primitives-policy", "--base", "pick_place-primitives"]
    lost = _insight(*args)  # not on the search path: a one-line error naming the preset
    assert lost.returncode == 2 and "unknown skill preset 'tip'" in lost.stderr, lost.stderr

    res = _insight("--config-dir", str(d), *args)
    assert res.returncode == 0, res.stderr[-3000:]
    lineage = base_store.lineage("tip-acquired")
    assert lineage.extra["labels"] == ["rotate the block upright"]
    merged = base_store.lineage("tip-train")
    assert {str(p) for p in merged.parents} >= {str(base_store.resolve("tip-acquired"))}
    assert base_store.versions("tip-policy")
    report = (base_store.path("tip-report") / "report.md").read_text()
    assert "end-to-end success (tip_block, 1 held-out seeds" in report  # the custom task
    assert "retention (pick_place, 1 seeds" in report
