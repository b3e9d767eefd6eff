"""Evaluation runs known primitives with the skill's completion check, on its own task only."""

from __future__ import annotations

import numpy as np

from insight.acquisition.evaluate import EvalReport, evaluate
from insight.acquisition.skill import load_skill
from insight.acquisition.trial import KnownOutcome
from insight.flows.evaluate import evaluation_checks
from insight.sim import make_env
from insight.vlm import load_vlm_preset, make_vlm

APPROACH, PUSH = "move gripper to the drawer handle", "push the drawer closed"


def _summary(evaluation: EvalReport, **fields):
    """A one-trial drawer_close flywheel summary around `evaluation`; `fields` set the rest."""
    from insight.acquisition.report import FlywheelSummary

    base = dict(skill="drawer_close", trials=1, accepted=1, acquired_episodes=1)
    base |= dict(acquired_primitives=[], vlm_calls=0, vlm_cache_hits=0, wall_s=1.0)
    return FlywheelSummary(**base, evaluation=evaluation, **fields)


def _evaluate_drawer_close(env, vlm, known, seeds: list[int], **kwargs) -> EvalReport:
    """`evaluate` on drawer_close with its two known primitives."""
    return evaluate(
        env,
        vlm,
        known,
        task="drawer_close",
        instruction="close the drawer",
        vocabulary={APPROACH, PUSH},
        seeds=seeds,
        **kwargs,
    )


def _set_slide(env, slide: int, q: float) -> None:
    """Put the drawer at `q` (0: shut), at rest."""
    import mujoco

    env.data.qpos[slide] = q
    env.data.qvel[:] = 0.0
    mujoco.mj_forward(env.model, env.data)


def test_evaluation_ends_the_approach_by_the_completion_check(tmp_path):
    env = make_env("drawer_close", width=32, height=32)
    try:
        vlm = make_vlm(load_vlm_preset("sim_exact"), store=tmp_path, grounding=env)
        cfg = load_skill("drawer_close")
        ended = {}

        def known(
            env, label, obs, check
        ):  # drive straight to the handle; stop when the check fires
            for step in range(60):
                if check is not None and check(obs):
                    ended[label] = ("completion_check", step)
                    return KnownOutcome(ended_by="completion_check", steps=step), obs
                target = env.site_pos("cabinet_handle") if label == APPROACH else env.tcp_pose()[0]
                obs = env.step(
                    np.concatenate([target - env.tcp_pose()[0], np.zeros(4)])
                ).observation
            ended[label] = ("step_limit", 60)
            return KnownOutcome(ended_by="step_limit", steps=60), obs

        report = _evaluate_drawer_close(
            env, vlm, known, [0], completion_check_for=evaluation_checks(cfg, vlm, "drawer_close")
        )
        assert report.episodes == 1 and not report.errors
        assert ended[APPROACH][0] == "completion_check" and ended[APPROACH][1] < 60
        assert ended[PUSH] == ("step_limit", 60)  # no check configured for the push
        assert (
            evaluation_checks(cfg, vlm, "drawer_open")(APPROACH) is None
        )  # retention: learned termination
        off = cfg.model_copy(
            update={
                "completion_check": cfg.completion_check.model_copy(update={"in_evaluation": False})
            }
        )
        assert evaluation_checks(off, vlm, "drawer_close")(APPROACH) is None
    finally:
        env.close()


def test_report_says_which_primitives_a_completion_check_could_end():
    from insight.acquisition.report import markdown

    def summary(checked):
        ev = EvalReport(
            task="drawer_close", seeds=[0], successes=1, episodes=1, completion_checked=checked
        )
        return _summary(ev)

    assert "VLM completion check on: move gripper to" in markdown(summary(["move gripper to"]), {})
    assert "completion check" not in markdown(summary([]), {})


def test_a_task_undone_by_the_retreat_home_is_counted_apart(tmp_path, monkeypatch):
    """A drawer shut by the plan and dragged open again on the way home fails, and says so."""
    from insight.acquisition.report import markdown

    env = make_env("drawer_close", width=32, height=32)
    try:
        vlm = make_vlm(load_vlm_preset("sim_exact"), store=tmp_path, grounding=env)
        slide = env.model.joint("cabinet_slide").qposadr[0]

        def known(env, label, obs, check):
            if label == PUSH:
                _set_slide(env, slide, 0.0)
            return KnownOutcome(ended_by="progress", steps=1), env.observe()

        home, calls = env.home, []

        def dragging_home(
            *a, **k
        ):  # the final retreat (the 2nd home of the trial) reopens the drawer
            out = home(*a, **k)
            calls.append(1)
            if len(calls) == 2:
                _set_slide(env, slide, 0.08)
                out = env.observe()
            return out

        monkeypatch.setattr(env, "home", dragging_home)
        report = _evaluate_drawer_close(env, vlm, known, [0])
        assert report.successes == 0 and report.undone_by_home == 1
        summary = _summary(report)
        assert "undone by the retreat home (sim truth) | 1 |" in markdown(summary, {})
    finally:
        env.close()


def test_report_names_the_seeds_that_failed(tmp_path):
    """Of two seeds, the one whose drawer the known steps left open is named as failed."""
    from insight.acquisition.report import markdown

    env = make_env("drawer_close", width=32, height=32)
    try:
        vlm = make_vlm(load_vlm_preset("sim_exact"), store=tmp_path, grounding=env)
        slide = env.model.joint("cabinet_slide").qposadr[0]
        pushes = []

        def known(env, label, obs, check):  # shuts the drawer on the first episode only
            if label == PUSH:
                pushes.append(1)
                if len(pushes) == 1:
                    _set_slide(env, slide, 0.0)
            return KnownOutcome(ended_by="progress", steps=1), env.observe()

        report = _evaluate_drawer_close(env, vlm, known, [3, 4])
        assert (report.successes, report.failed_seeds) == (1, [4])
        summary = _summary(report, retention=[report.model_copy(update={"task": "drawer_open"})])
        text = markdown(summary, {})
        assert text.count("; failed seeds 4 |") == 2  # end-to-end and retention rows
    finally:
        env.close()


def test_success_rate_interval_is_wilsons():
    def report(k: int, n: int) -> EvalReport:
        return EvalReport(task="pour", seeds=list(range(n)), successes=k, episodes=n)

    lo, hi = report(24, 25).interval()
    assert (round(lo, 3), round(hi, 3)) == (0.805, 0.993)
    assert report(24, 25).interval_text() == "95% CI 80-99%"
    assert report(25, 25).interval()[1] == 1.0 and report(0, 25).interval()[0] == 0.0
    assert report(0, 0).interval() == (0.0, 1.0)
    assert report(22, 25).interval()[1] > lo  # they overlap: one run of 25 seeds cannot order them


def test_funnel_counts_each_step_alone_beside_the_cumulative_count():
    from insight.acquisition.evaluate import funnel
    from insight.acquisition.trial import PrimitiveRecord, TrialResult
    from insight.schemas import Plan

    steps = ["approach", "tilt forward", "tilt back"]
    plan = Plan(primitive_sequence=steps)

    def trial(*done: bool, end: str = "progress") -> TrialResult:
        recs = [
            PrimitiveRecord(label=s, known=True, ended_by=end, steps=1, truth_done=d)
            for s, d in zip(steps, done, strict=True)
        ]
        return TrialResult(seed=0, plan=plan, primitives=recs)

    runs = [
        trial(True, False, True),
        trial(True, True, True),
        trial(False, True, False, end="stall"),
    ]
    out = funnel(runs)
    assert [(f.succeeded, f.achieved) for f in out] == [(2, 2), (1, 2), (1, 2)]
    assert out[0].ended_by == {"progress": 2, "stall": 1}
    assert out[0].ends_text() == "progress 2, stall 1"
