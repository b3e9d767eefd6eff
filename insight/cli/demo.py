"""`insight demo`: the main job on embedded defaults, ending with the flywheel's report."""

from __future__ import annotations

import typer
from rich.console import Console
from rich.table import Table

from insight.cli.common import StoreOpt, user_errors
from insight.robots.operator import make_operator
from insight.storage import open_store

console = Console()

PAPER = {  # figures reported in the paper, for context next to what this run measured
    "flip": "75% after 246 acquired rotate-block rollouts (479 attempts); upper bound 80%",
    "drawer_close": "70 acquired in 82 episodes; 100% over 25 trials, open retained",
    "twist": "20 acquired in 23 trials; 92% end-to-end",
    "pour": "20 acquired in 31 trials; 96% end-to-end",
    "sweep": "5/5 evaluation trials",
    "twist_then_pour": "80% end-to-end over 25 trials",
}


def show_summary(summary, store_root) -> None:
    from insight.acquisition.report import pct  # heavy: matplotlib (~1 s), only after a run

    table = Table(
        "metric", "this run", title=f"flywheel: {summary.skill} (VLM preset {summary.vlm})"
    )
    table.add_row("trials", str(summary.trials))
    judge = "oracle" if summary.oracle_used else "no oracle: all without error"
    table.add_row(
        f"accepted ({judge})", f"{summary.accepted} ({100 * summary.yield_rate:.0f}% yield)"
    )
    if summary.oracle:
        o = summary.oracle
        table.add_row(
            "oracle vs sim truth", f"precision {pct(o.precision)}, recall {pct(o.recall)}"
        )
    table.add_row("acquired gap episodes", str(summary.acquired_episodes))
    table.add_row("acquired primitives", ", ".join(summary.acquired_primitives) or "-")
    if summary.kept_known_episodes:
        table.add_row("kept known episodes", str(summary.kept_known_episodes))
    if summary.train_seed is not None:
        table.add_row("policy training seed", str(summary.train_seed))
    if summary.before:
        b = summary.before
        table.add_row(
            f"before acquisition: base policy ({b.episodes} held-out seeds)",
            f"{100 * b.success_rate:.0f}% ({b.successes}/{b.episodes})",
        )
    if summary.evaluation:
        e = summary.evaluation
        table.add_row(
            f"end-to-end success after ({e.episodes} held-out seeds; {e.judged_by})",
            f"{100 * e.success_rate:.0f}% ({e.successes}/{e.episodes}; {e.interval_text()})",
        )
        for f in e.funnel:
            table.add_row(
                f"  {f.label} (sim check right after it: with every earlier step; alone)",
                f"{f.succeeded}/{f.attempted}; {f.achieved}; ended by {f.ends_text()}",
            )
    for r in summary.retention:
        table.add_row(
            f"retention: {r.task} ({r.episodes} seeds)",
            f"{100 * r.success_rate:.0f}% ({r.successes}/{r.episodes})",
        )
    table.add_row("VLM calls (cache hits)", f"{summary.vlm_calls} ({summary.vlm_cache_hits})")
    table.add_row("wall time", f"{summary.wall_s:.0f} s")
    if summary.skill in PAPER:
        table.add_row("paper", PAPER[summary.skill])
    console.print(table)
    report = open_store(store_root).path(f"{summary.skill}-report")
    console.print(f"report and plots: {report}/report.md, {report}/*.png")


@user_errors
def flywheel(
    skill: str = typer.Argument(..., help="Skill preset (configs/skills) or a skill YAML path."),
    checkpoint: str = typer.Option(
        None, help="Policy that runs known primitives (default: the skill's base)."
    ),
    base: str = typer.Option(
        None, help="Base primitive dataset to merge into (default: the skill's base)."
    ),
    max_trials: int = typer.Option(None, help="Override the preset's trial budget."),
    target_successes: int = typer.Option(None, help="Stop after this many accepted trials."),
    retrain_steps: int = typer.Option(None, help="Training steps after the merge."),
    retrain_lr: float = typer.Option(
        None, help="Peak learning rate of the retrain (default: the skill's, else the policy's)."
    ),
    eval_episodes: int = typer.Option(None, help="Held-out evaluation episodes."),
    retention_episodes: int = typer.Option(
        None, help="Episodes per base task for the retention check."
    ),
    runner: str = typer.Option("default", help="Task runner preset (configs/runner), e.g. dask-2."),
    operator: str = typer.Option(
        "auto", help="auto (sim) or cli (a person confirms resets, may override)."
    ),
    vlm: str = typer.Option(
        None, help="VLM preset (configs/vlm; default the skill's: sim, the fallible offline one)."
    ),
    no_oracle: bool = typer.Option(
        False, "--no-oracle", help="Ablation: accept every trial that ran without error."
    ),
    failure_aware: bool = typer.Option(
        None,
        "--failure-aware/--no-failure-aware",
        help="Rejected attempts feed the next proposal (default: the skill's).",
    ),
    eval_seeds: int = typer.Option(None, "--eval-seeds", help="First held-out evaluation seed."),
    keeps_checked: bool = typer.Option(
        None,
        "--keeps-checked/--no-keeps-checked",
        help="Train on accepted trials' VLM-checked known runs too (default: the skill's).",
    ),
    axis_locked: bool = typer.Option(
        None,
        "--axis-locked/--no-axis-locked",
        help="Run acquired gaps on their axis only (default: the skill's, on).",
    ),
    train_seed: int = typer.Option(
        None,
        "--train-seed",
        help="Seed of the retrain (default: the train preset's); finished trials are reused.",
    ),
    store: StoreOpt = None,
) -> None:
    """Acquire a skill's missing primitives, merge, retrain, evaluate, and print the report."""
    # heavy: Prefect (~1-2 s), the flows' stacks and insight.vlm (~50 ms); `insight --help` needs
    # none of them
    from insight.acquisition.skill import load_skill
    from insight.flows.bootstrap import require_base
    from insight.flows.flywheel import flywheel as flywheel_flow
    from insight.orchestration.server import prefect_api
    from insight.orchestration.task_runners import load_runner
    from insight.vlm.config import load_vlm_preset

    cfg = load_skill(skill, vlm=vlm)  # inputs checked before Prefect starts
    load_vlm_preset(cfg.vlm)
    load_runner(runner)
    make_operator(operator)
    st = open_store(store)
    require_base(st, cfg, checkpoint, base)
    with prefect_api():
        summary = flywheel_flow(
            skill,
            checkpoint=checkpoint,
            base=base,
            max_trials=max_trials,
            target_successes=target_successes,
            retrain_steps=retrain_steps,
            eval_episodes=eval_episodes,
            retention_episodes=retention_episodes,
            store=str(st.root),
            operator=operator,
            runner=runner,
            vlm=vlm,
            oracle=False if no_oracle else None,
            failure_aware=failure_aware,
            eval_seed_offset=eval_seeds,
            keeps_checked=keeps_checked,
            axis_locked=axis_locked,
            train_seed=train_seed,
            retrain_lr=retrain_lr,
        )
    show_summary(summary, st.root)


@user_errors
def demo(
    quick: bool = typer.Option(
        False, "--quick", help="Smoke sizes (a few minutes; too little data to expect success)."
    ),
    from_scratch: bool = typer.Option(
        False,
        "--from-scratch",
        help="Build the base here (demos, ingest, segment, train) instead of "
        "importing the shipped one (about an hour on 2 cores).",
    ),
    skill: str = typer.Option("flip", help="Skill preset to acquire (configs/skills)."),
    store: StoreOpt = None,
) -> None:
    """Run the flywheel for a skill from its shipped base (or one built here), and print \
the report."""
    # heavy: Prefect (~1-2 s), the flows' stacks and insight.vlm (~50 ms), not for `insight --help`
    from insight.acquisition.skill import load_skill
    from insight.flows.bootstrap import shipped_base
    from insight.flows.demo import demo as demo_flow
    from insight.orchestration.server import prefect_api

    load_skill(skill)  # before Prefect starts
    st = open_store(store)
    base = (
        "built here"
        if from_scratch or shipped_base(skill) is None
        else f"shipped base {shipped_base(skill)}"
    )
    console.print(
        f"[bold]InSight demo[/bold] ({'quick' if quick else 'full'}, {base}) -> store {st.root}"
    )
    with prefect_api():
        summary = demo_flow(skill=skill, quick=quick, from_scratch=from_scratch, store=str(st.root))
    show_summary(summary, st.root)
