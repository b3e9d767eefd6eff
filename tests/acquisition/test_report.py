"""The flywheel report's success curve: trials counted once per acquisition, the plot drawn."""

from __future__ import annotations

from insight.acquisition.report import CurvePoint, cumulative_trials, plot_curve


def _point(
    trials: int, buffer: str | None, buffer_trials: int = 0, acquired: int = 0
) -> CurvePoint:
    return CurvePoint(
        acquired_episodes=acquired,
        acquired_primitives=int(acquired > 0),
        trials=trials,
        success_rate=0.5,
        buffer=buffer,
        buffer_trials=buffer_trials,
    )


def test_a_bigger_target_from_the_same_policy_counts_its_trials_once():
    history = [_point(0, None), _point(40, "buf-a", 40, 25)]
    assert cumulative_trials(history, "buf-a", 90) == 90  # trials 1-40 ran again from the cache


def test_a_run_from_another_policy_adds_its_trials():
    history = [_point(0, None), _point(40, "buf-a", 40, 25), _point(90, "buf-a", 90, 50)]
    assert cumulative_trials(history, "buf-b", 30) == 120


def test_points_from_reports_without_buffers_still_count():
    history = [_point(0, None), _point(60, None)]  # written before buffers were kept
    assert cumulative_trials(history, "buf-a", 10) == 70


def test_curve_plot_with_the_paper_points_and_upper_bound(tmp_path):
    points = [_point(0, None), _point(40, "a", 40, 25), _point(90, "a", 90, 50)]
    path = plot_curve(points, tmp_path / "curve.png", "flip")
    assert path.stat().st_size > 5000


def test_funnel_plot_ends_with_the_task_score(tmp_path, monkeypatch):
    import matplotlib.axes

    from insight.acquisition.evaluate import EvalReport, FunnelStep
    from insight.acquisition.report import plot_funnel

    drawn = {}
    barh = matplotlib.axes.Axes.barh
    monkeypatch.setattr(
        matplotlib.axes.Axes,
        "barh",
        lambda self, y, w, **kw: drawn.update(zip(y, w, strict=True)) or barh(self, y, w, **kw),
    )
    steps = [FunnelStep(label="move gripper to the block", attempted=4, succeeded=1)]
    report = EvalReport(task="flip", seeds=[0, 1, 2, 3], episodes=4, successes=3, funnel=steps)
    assert plot_funnel(report, tmp_path / "funnel.png").stat().st_size > 5000
    assert drawn == {"1. move gripper to the block": 25.0, "task success (end state)": 75.0}


def _summary(**fields):
    """A flywheel summary of 20 accepted trials; `fields` set the rest."""
    from insight.acquisition.report import FlywheelSummary

    base = dict(accepted=20, acquired_episodes=20, vlm_calls=0, vlm_cache_hits=0, wall_s=1.0)
    return FlywheelSummary(**{**base, **fields})


def test_spread_gives_each_draw_then_mean_range_and_pooled_retention():
    from insight.acquisition.evaluate import EvalReport
    from insight.acquisition.report import FlywheelSummary, spread

    def run(succ: int, top: int, side: int) -> FlywheelSummary:
        ev = EvalReport(task="twist", seeds=list(range(25)), episodes=25, successes=succ)
        kept = [
            EvalReport(task=t, seeds=list(range(15)), episodes=15, successes=n)
            for t, n in (("top", top), ("side", side))
        ]
        return _summary(
            skill="twist",
            trials=33,
            acquired_primitives=["twist open the cap"],
            evaluation=ev,
            retention=kept,
        )

    not_evaluated = run(0, 0, 0).model_copy(update={"evaluation": None})
    lines = spread(
        [("seed 0", run(22, 14, 15)), ("seed 1", run(18, 15, 13)), ("seed 2", not_evaluated)]
    )
    assert lines == [
        "  seed 0: end-to-end 22/25 (88%), retention top 14/15, side 15/15",
        "  seed 1: end-to-end 18/25 (72%), retention top 15/15, side 13/15",
        "  over 2 runs: end-to-end mean 80%, range 72%-88%",
        "  retention top: 29/30 pooled, range 93%-100%",
        "  retention side: 28/30 pooled, range 87%-100%",
    ]
    assert spread([("seed 2", not_evaluated)]) == []


def test_the_report_says_how_acquired_gaps_ran_when_not_the_default_lock():
    from insight.acquisition.report import markdown

    base = _summary(skill="pour", trials=30, acquired_primitives=["tilt bottle forward to pour"])
    assert base.gap_lock_text == ""
    median = base.model_copy(update={"median_gaps": ["tilt bottle"]})
    assert "'tilt bottle' end at their median travel" in markdown(median, {})
    free = median.model_copy(update={"axis_locked": False})
    assert "acquired gaps not locked to their axis" in markdown(free, {})
