"""cpu-small end to end: train on a tiny dataset, publish, resume after a crash, LoRA retraining
from a checkpoint, load, and run primitives (steered by label) in an env and in the sim."""

from __future__ import annotations

import json

import numpy as np
import pytest

from insight.policy.presets import load_policy_preset
from insight.policy.runner import load_policy, run_primitive
from insight.policy.training import train
from tests.policy.conftest import LABELS, PointEnv

STEERING_STEPS = 150


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    from insight.storage import open_store

    return open_store(tmp_path_factory.mktemp("store"))


@pytest.fixture(scope="module")
def trained(tiny_dataset, store):
    return train(tiny_dataset, "cpu-small", steps=STEERING_STEPS, store=store, out="tiny-policy")


def test_published_checkpoint_lineage(trained, store):
    rec = store.lineage("tiny-policy")
    assert rec.kind == "checkpoint" and rec.stage == "train"
    assert rec.extra["steps"] == STEERING_STEPS and rec.extra["preset"] == "cpu-small"
    assert rec.extra["vocabulary"] == sorted(LABELS)
    assert np.isfinite(rec.extra["final_loss"])
    assert (trained / "pretrained_model" / "model.safetensors").is_file()
    assert (
        json.loads((trained / "pretrained_model" / "config.json").read_text())["type"] == "film_cnn"
    )


def test_label_steers_motion_and_progress_ends_it(trained):
    """Same start, two prompts: the policy must move the opposite ways the demos did."""
    policy = load_policy(trained)
    moved = {}
    for label in LABELS:
        env = PointEnv()
        env.reset(3)
        roll = run_primitive(policy, env, label, max_steps=40)
        assert roll.actions.shape == (roll.outcome.steps, 7)
        assert roll.states.shape == (roll.outcome.steps + 1, 7)
        moved[label] = float(roll.states[-1, 0] - roll.states[0, 0])
    assert moved["move left"] < -0.02 and moved["move right"] > 0.02, moved


def test_end_conditions(trained):
    policy = load_policy(trained)
    env = PointEnv()
    env.reset(0)
    roll = run_primitive(policy, env, "move left", max_steps=3, progress_threshold=2.0)
    assert roll.outcome.ended_by == "step_limit" and roll.outcome.steps == 3
    env.reset(0)
    calls = []
    roll = run_primitive(
        policy,
        env,
        "move left",
        progress_threshold=2.0,
        completion_check=lambda label, obs: calls.append(label) or len(calls) >= 2,
    )
    assert roll.outcome.ended_by == "completion_check" and roll.outcome.steps == 2
    env.reset(0)
    roll = run_primitive(
        policy, env, "move left", progress_threshold=2.0, stall_speed=1.0, stall_steps=4
    )
    assert roll.outcome.ended_by == "stall" and roll.outcome.steps == 4

    class Broken(PointEnv):
        def step(self, action):
            raise RuntimeError("arm fault")

    broken = Broken()
    broken.reset(0)
    roll = run_primitive(policy, broken, "move left")
    assert roll.outcome.ended_by == "error" and "arm fault" in roll.outcome.error


def test_resume_after_crash_matches_uninterrupted(tiny_dataset, store):
    preset = load_policy_preset("cpu-small")
    preset = preset.model_copy(
        update={"train": preset.train.model_copy(update={"save_freq": 2, "batch_size": 4})}
    )
    full = train(tiny_dataset, preset, steps=6, store=store, out="full-run")

    def crash(status):
        if status.step == 3:
            raise KeyboardInterrupt("simulated crash")

    with pytest.raises(KeyboardInterrupt):
        train(tiny_dataset, preset, steps=6, store=store, out="crashed-run", on_step=crash)
    seen = []
    resumed = train(
        tiny_dataset,
        preset,
        steps=6,
        store=store,
        out="crashed-run",
        resume=True,
        on_step=seen.append,
    )
    assert [x.step for x in seen] == [3, 4, 5, 6]  # continued from the step-2 checkpoint
    assert seen[-1].start_step == 2 and seen[-1].line().startswith("step 6/6: loss ")
    a = json.loads((full / "insight_policy.json").read_text())
    b = json.loads((resumed / "insight_policy.json").read_text())
    assert a["steps"] == b["steps"] == 6
    assert b["final_loss"] == pytest.approx(a["final_loss"], rel=1e-4)


def test_a_training_seed_replaces_the_presets_and_is_recorded(tiny_dataset, store):
    """`seed=` (the flywheel's --train-seeds) draws another run; None and the preset's own seed
    are the same run, weights and all."""
    preset = load_policy_preset("cpu-small")
    preset = preset.model_copy(update={"train": preset.train.model_copy(update={"batch_size": 4})})
    runs = {
        name: train(tiny_dataset, preset, steps=3, store=store, out=name, seed=seed)
        for name, seed in (("seed-none", None), ("seed-own", preset.train.seed), ("seed-7", 7))
    }
    meta = {n: json.loads((p / "insight_policy.json").read_text()) for n, p in runs.items()}
    assert [meta[n]["seed"] for n in runs] == [preset.train.seed, preset.train.seed, 7]
    weights = {
        n: (p / "pretrained_model" / "model.safetensors").read_bytes() for n, p in runs.items()
    }
    assert weights["seed-none"] == weights["seed-own"]
    assert weights["seed-7"] != weights["seed-none"]
    assert store.lineage("seed-7").extra["seed"] == 7


def test_a_retrain_learning_rate_is_this_runs_only(tiny_dataset, store):
    """`lr=` (a skill's `retrain_lr`) sets the optimizer's and the schedule's peak for one run;
    the checkpoint's saved config keeps the policy's own, so a retrain from it starts there."""
    from insight.policy.training import prepare

    first = train(tiny_dataset, "cpu-small", steps=2, store=store, out="lr-base", lr=1e-4)
    own = load_policy_preset("cpu-small").policy["optimizer_lr"]
    saved = json.loads((first / "pretrained_model" / "config.json").read_text())
    assert saved["optimizer_lr"] == own != 1e-4
    assert store.lineage("lr-base").extra["lr"] == 1e-4
    s = prepare(tiny_dataset, "cpu-small", steps=400, init_from="lr-base", store=store, lr=3e-4)
    assert (s.tcfg.optimizer.lr, s.tcfg.scheduler.peak_lr) == (3e-4, 3e-4)
    for _ in range(s.tcfg.scheduler.num_warmup_steps // 8 + 1):  # past the auto-scaled warmup
        s.optimizer.step()
        s.scheduler.step()
    assert s.optimizer.param_groups[0]["lr"] == pytest.approx(3e-4, rel=0.02)
    plain = prepare(tiny_dataset, "cpu-small", steps=400, init_from="lr-base", store=store)
    assert plain.tcfg.optimizer.lr == own and plain.run_dir != s.run_dir


def test_lora_retrain_from_checkpoint(tiny_dataset, store):
    """LoRA on a local SmolVLA base (a cpu-smolvla checkpoint), then --init-from the adapter."""
    base = train(tiny_dataset, "cpu-smolvla", steps=2, store=store, out="smolvla-base")
    assert (
        base / "pretrained_model" / "backbone" / "tokenizer.json"
    ).is_file()  # loads without the cache
    preset = load_policy_preset("smolvla-lora").model_copy(
        update={
            "pretrained": None,
            "needs": [],
            "policy": {},
            "train": load_policy_preset("cpu-smolvla").train,
        }
    )
    first = train(tiny_dataset, preset, steps=2, init_from=base, store=store, out="lora")
    model = first / "pretrained_model"
    assert (model / "adapter_config.json").is_file() and not (model / "model.safetensors").exists()
    second = train(tiny_dataset, preset, steps=2, init_from="lora@v1", store=store, out="lora")
    assert json.loads((second / "insight_policy.json").read_text())["init_from"].endswith(
        "pretrained_model"
    )
    policy = load_policy(second)
    env = PointEnv()
    env.reset(0)
    action, progress = policy.act(env.observe(), "move left")
    assert action.shape == (7,) and np.isfinite(progress)


def test_run_plan_in_sim_with_recording(trained, tmp_path, tmp_store):
    """The real MuJoCo sim: every plan label runs, outcomes are scored, a rerun file is written."""
    from typer.testing import CliRunner

    from insight.cli.main import app

    rrd = tmp_path / "plan.rrd"
    r = CliRunner().invoke(
        app,
        [
            "run-plan",
            "--checkpoint",
            str(trained),
            "--task",
            "pick_place",
            "--seed",
            "0",
            "--max-steps",
            "3",
            "--record",
            str(rrd),
        ],
    )
    assert r.exit_code == 0, r.output
    from insight.sim.tasks.registry import load_task_spec

    for label in load_task_spec("pick_place").labels():
        assert label in r.output
    assert "task pick_place seed 0:" in r.output
    assert rrd.stat().st_size > 1000


def test_run_plan_runs_acquired_gaps_inside_their_envelopes(trained, store):
    """`insight run-plan` runs a checkpoint as trials do: its runner carries the envelopes of the
    gaps in its training data (the tiny dataset's single-axis moves), and `run_task_plan` keeps
    each label inside its runner's envelope (locked to drx with no travel, the reach stays put;
    unlocked, the same policy moves the hand)."""
    from insight.acquisition.runtime import PolicyRunner, checkpoint_runner
    from insight.acquisition.task_plan import run_task_plan
    from insight.policy.data import MotionEnvelope

    assert set(checkpoint_runner(str(store.root), str(trained)).envelopes) == set(LABELS)
    label = "move gripper to the block"

    def travel(envelopes) -> float:
        rolls = []
        runner = PolicyRunner(
            load_policy(trained), max_steps=8, envelopes=envelopes, on_rollout=rolls.append
        )
        run_task_plan(runner, "pick_place", seed=0)
        states = next(r.states for r in rolls if r.outcome.label == label)
        return float(np.linalg.norm(states[:, :3] - states[0, :3], axis=1).max())

    still = MotionEnvelope((3,), (0.0,) * 6, (0.0,) * 6)
    assert travel({label: still}) < 1e-3 < 5e-3 < travel({})


def test_run_plan_on_the_arm_and_an_unknown_robot(trained, tmp_store):
    from typer.testing import CliRunner

    from insight.cli.main import app

    args = ["run-plan", "--checkpoint", str(trained), "--task", "pick_place", "--max-steps", "2"]
    r = CliRunner().invoke(app, [*args, "--robot", "sim-panda"])
    assert r.exit_code == 0 and "task pick_place seed 0:" in r.output, r.output
    bad = CliRunner().invoke(app, [*args, "--robot", "panda"])
    assert (
        bad.exit_code == 2
        and "sim robot must be one of sim, sim-gripper, sim-panda, sim-xarm7" in bad.output
    )


def test_run_plan_prints_a_home_step_without_progress(trained, tmp_store):
    """twist_then_pour homes between its sub-skills: that step has no learned progress to print
    (it raised a TypeError in the formatting)."""
    from typer.testing import CliRunner

    from insight.cli.main import app
    from insight.schemas import HOME_STEP

    args = ["run-plan", "--checkpoint", str(trained), "--task", "twist_then_pour"]
    r = CliRunner().invoke(app, [*args, "--max-steps", "1"])
    assert r.exit_code == 0, r.output
    home = next(line for line in r.output.splitlines() if line.startswith(HOME_STEP))
    assert "progress     -" in home and "task twist_then_pour seed 0:" in r.output
