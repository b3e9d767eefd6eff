"""The flywheel through `XArmEnv` on the xArm SDK twin (robot preset xarm-twin), under Prefect:
a fault mid-trial commits nothing; a short flywheel runs acquisition, merge, retraining and
evaluation judged by the oracle, with the twin's scene used only to score the oracle."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from insight.acquisition.evaluate import ORACLE
from insight.robots.config import load_robot_config
from insight.storage import StoreError
from tests.acquisition.conftest import skill_file, vlm_file


def _twin_robot(tmp_path: Path, name: str, faults: list[dict] | None = None) -> str:
    raw = load_robot_config("xarm-twin")
    raw["twin"] = {**raw["twin"], "faults": faults or []}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(raw))
    return str(path)


FAULTS = {
    "error": ({"kind": "error", "code": 31}, "XArmError: xArm set_position returned code 1"),
    "disconnect": ({"kind": "disconnect"}, "code -1"),
    "camera_stop": ({"kind": "camera_stop", "camera": "scene"}, "CameraError"),
    "pose_nan": ({"kind": "pose_nan"}, "non-finite pose"),
    "pose_jump": ({"kind": "pose_jump", "jump_mm": [0, 0, 60]}, "jumped"),
}


@pytest.mark.parametrize("kind", list(FAULTS))
def test_a_fault_mid_trial_stops_the_arm_and_commits_nothing(
    kind, base_store, prefect_harness, tmp_path
):
    from insight.acquisition import runtime
    from insight.acquisition.buffer import TrialBuffer
    from insight.flows.acquire import acquire

    fault, text = FAULTS[kind]
    robot = _twin_robot(tmp_path, f"twin-{kind}", [{**fault, "after_moves": 3}])
    name = f"fliptwin{kind.replace('_', '')}"
    skill = skill_file(  # an oracle that accepts anything: only the fault can keep a trial out
        tmp_path,
        vlm=vlm_file(tmp_path, oracle_false_positive_rate=1.0),
        robot=robot,
        name=name,
        trial_seed_offset=40_000,
        max_trials=3,  # the fault ends the run: no later trial tries a stopped arm
    )
    before = base_store.versions("pick_place-primitives")
    m = acquire(skill, store=str(base_store.root))
    assert m.trials == 1 and m.accepted == 0 and m.acquired is None
    with pytest.raises(StoreError):
        base_store.resolve(f"{name}-acquired")
    assert base_store.versions("pick_place-primitives") == before
    assert m.failed is None  # the trial's gap episodes (none: it stopped first) are dropped
    env = runtime._env("flip", robot)
    api = env.twin.api
    assert [f.kind for f in api.fired] == [fault["kind"]]
    assert api.moves == 3  # the fault came with the 3rd command and nothing moved the arm after
    assert not env.connected and api.calls[-1] == "disconnect"
    if kind != "disconnect":
        assert api.calls[-2] == "set_state" and api.state == 4
    [trial] = TrialBuffer(Path(m.buffer)).results("failed")
    assert text in trial.error and trial.verdict is None  # rejected with its cause, never judged
    assert trial.halted


def test_short_flywheel_through_xarm_env_is_judged_by_the_oracle(
    base_store, prefect_harness, tmp_path
):
    from insight.acquisition import runtime
    from insight.flows.flywheel import flywheel
    from insight.sim.xarm_twin import TwinXArmEnv

    robot = _twin_robot(tmp_path, "twin-flywheel")
    skill = skill_file(
        tmp_path,
        vlm=vlm_file(tmp_path, oracle_false_positive_rate=1.0),
        robot=robot,
        name="fliptwin",
        trial_seed_offset=41_000,
        max_trials=2,
    )
    summary = flywheel(skill, store=str(base_store.root))
    env = runtime._env("flip", robot)
    assert type(env) is TwinXArmEnv and env.connected  # XArmEnv's code, still connected
    assert summary.trials >= 1 and summary.accepted == 1 and summary.acquired_episodes >= 1
    assert base_store.versions("fliptwin-policy") == [1]
    ev = summary.evaluation
    assert ev.judged_by == ORACLE and ev.successes == ev.oracle_successes  # no truth passed up
    assert ev.funnel == [] and ev.twin_truth_successes is not None  # the scene: reported beside
    assert [r.judged_by for r in summary.retention] == [ORACLE]
    assert summary.oracle is not None and summary.oracle.judged == summary.trials  # vs the scene
    report = (base_store.path("fliptwin-report") / "report.md").read_text()
    assert "judged by VLM oracle" in report and "twin scene truth" in report


def test_a_faulted_trial_runs_again_once_the_fault_is_cleared(
    base_store, prefect_harness, tmp_path
):
    from insight.acquisition import runtime
    from insight.acquisition.buffer import TrialBuffer
    from insight.flows.acquire import acquire

    robot = _twin_robot(tmp_path, "twin-clear", [{"kind": "disconnect", "after_moves": 3}])
    skill = skill_file(
        tmp_path,
        vlm=vlm_file(tmp_path, oracle_false_positive_rate=1.0),
        robot=robot,
        name="fliptwinclear",
        trial_seed_offset=41_000,
    )
    first = acquire(skill, store=str(base_store.root))
    assert first.accepted == 0 and TrialBuffer(Path(first.buffer)).results("failed")[0].halted
    _twin_robot(tmp_path, "twin-clear")  # the person clears the fault: same config, no fault
    runtime._env.cache_clear()  # a new process would build a new connection
    again = acquire(skill, store=str(base_store.root))
    assert again.buffer == first.buffer  # same code and config: the same trial buffer
    assert again.trials == 1 and again.accepted == 1  # not the cached, faulted result
    assert TrialBuffer(Path(again.buffer)).results("failed") == []
