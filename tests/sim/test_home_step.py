"""The reserved home step in the sim: a YAML step with no script or gap, run by the env's own
`home()` in scripted rollouts, done at the home pose; twist_then_pour homes between its parts."""

from __future__ import annotations

import numpy as np
import pytest

from insight.config import PresetError
from insight.schemas import HOME_STEP
from insight.sim import make_env
from insight.sim.scene import HOME_POS
from insight.sim.scripted import run_oracle
from insight.sim.tasks.config import HOME_DONE, StepConfig, load_task_file
from insight.sim.tasks.registry import task_path


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_twist_then_pour_oracle_homes_between_the_parts_and_succeeds(seed):
    env = make_env("twist_then_pour", cameras=())
    states: list[np.ndarray] = []
    apart: list[float] = []  # cap to bottle, xy

    def on_step(obs, action):
        states.append(obs.state.copy())
        cap, bottle = env.body_pose("bottle_cap")[0], env.body_pose("bottle")[0]
        apart.append(float(np.linalg.norm(cap[:2] - bottle[:2])))

    r = run_oracle(env, seed, on_step=on_step)
    assert r.success, f"seed {seed}"
    labels = [s.label for s in r.segments]
    i = labels.index(HOME_STEP)
    assert (
        labels[i - 1] == "open gripper"
        and labels[i + 1] == "move gripper to the side of the bottle"
    )
    home = r.segments[i]
    assert apart[home.start_frame] > 0.07  # the cap was set aside by the bowl, not on the rim
    assert home.end_frame > home.start_frame  # the routine's commands are recorded like any step's
    assert (
        np.linalg.norm(states[home.start_frame][:3] - HOME_POS) > 0.05
    )  # away from home before it
    after = states[home.end_frame]  # the state the next step starts from
    assert np.linalg.norm(after[:3] - HOME_POS) < 0.005 and after[6] < 0.05


def test_the_home_step_is_a_step_with_no_script_that_every_task_knows():
    step = StepConfig(label=HOME_STEP)
    assert step.done == HOME_DONE and step.script is None and step.gap is None
    with pytest.raises(ValueError, match="homing routine"):
        StepConfig(label=HOME_STEP, script={"move": {"delta": [0, 0, 0.05]}})
    with pytest.raises(ValueError, match="needs a script or a gap"):
        StepConfig(label="return home")  # only the reserved label may go without
    env = make_env("pick_place", cameras=())  # a task whose plan has no home step
    env.reset(0)
    for _ in range(10):
        env.step(np.array([0.01, 0.0, -0.005, 0.0, 0.0, 0.0, 1.0]))
    assert not env.is_primitive_done(HOME_STEP) and env.primitive_margin(HOME_STEP) < 0
    env.home()
    assert env.is_primitive_done(HOME_STEP) and env.primitive_margin(HOME_STEP) > 0
    with pytest.raises(ValueError, match="no gap motion"):
        env.gap_motion(HOME_STEP)


def test_a_home_step_with_a_script_in_yaml_fails_with_the_file(tmp_path):
    text = task_path("pick_place").read_text()
    bad = tmp_path / "pick_place.yaml"
    step = f"  - label: {HOME_STEP}\n    script: {{gripper: {{close: false}}}}\n"
    bad.write_text(text.replace("plan:\n", "plan:\n" + step, 1))
    with pytest.raises(PresetError, match="homing routine"):
        load_task_file(bad)
