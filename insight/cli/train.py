"""`insight train` (steerable policy) and `insight run-plan` (execute a task's primitive plan)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from insight.cli.common import StoreOpt, get_store, user_errors
from insight.policy.presets import load_policy_preset, policy_presets
from insight.schemas.dataset import check_name


@user_errors
def train(
    dataset: Annotated[
        str | None, typer.Argument(help="Segmented dataset NAME\\[@vN] (or a dataset dir).")
    ] = None,
    preset: Annotated[str, typer.Option(help="configs/policy/<preset>.yaml")] = "cpu-small",
    steps: Annotated[
        int | None, typer.Option(help="Training steps (default: the preset's).")
    ] = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="Continue this run's last checkpoint.")
    ] = False,
    init_from: Annotated[
        str | None,
        typer.Option("--init-from", help="Start from this checkpoint (NAME@vN or dir)."),
    ] = None,
    out: Annotated[
        str | None, typer.Option(help="Checkpoint name (default: <dataset>-policy).")
    ] = None,
    list_: Annotated[bool, typer.Option("--list", help="List the presets and exit.")] = False,
    prefect: Annotated[
        bool,
        typer.Option(
            "--prefect/--no-prefect",
            help="Run as the Prefect flow `train` (cached, retriable, in the UI).",
        ),
    ] = True,
    store: StoreOpt = None,
) -> None:
    """Train a primitive-conditioned policy with a progress head; publish it as a checkpoint."""
    if list_:
        for p in policy_presets():
            needs = f" [needs {', '.join(p.needs)}]" if p.needs else ""
            typer.echo(f"{p.name:14s} {p.description}{needs}")
        return
    if dataset is None:
        raise ValueError("missing DATASET (NAME@vN of a segmented dataset); see --help")
    load_policy_preset(preset)  # unknown names fail here, with a suggestion (before Prefect starts)
    if out is not None:
        check_name(out)
    st = get_store(store)
    if prefect:  # heavy: Prefect (~1-2 s), only with --prefect
        from insight.flows.train import train_flow
        from insight.orchestration.server import prefect_api

        if "/" not in dataset:
            st.resolve(dataset)
        with prefect_api():
            ref = train_flow(
                dataset,
                preset,
                steps=steps,
                resume=resume,
                init_from=init_from,
                out=out,
                store=str(st.root),
            )
        rec = st.lineage(ref)
    else:  # heavy: torch and LeRobot's training stack (several s), not for --help or --list
        from insight.policy.training import train as run_train

        def report(status) -> None:
            if status.step % 50 == 0 or status.step == status.steps:
                typer.echo(status.line(), err=True)

        path = run_train(
            dataset,
            preset,
            steps=steps,
            resume=resume,
            init_from=init_from,
            out=out,
            store=st,
            on_step=report,
        )
        rec = st.lineage(f"{path.parent.name}@{path.name}")
    x = rec.extra
    typer.echo(
        f"{rec.ref}: {x['steps']} steps, final loss {x['final_loss']:.4f}, "
        f"{x['step_s']:.3f} s/step, labels {', '.join(x['vocabulary'])}"
    )


@user_errors
def run_plan(
    checkpoint: Annotated[str, typer.Option(help="Checkpoint NAME@vN or directory.")],
    task: Annotated[str, typer.Option(help="Task name (configs/tasks/<task>.yaml).")],
    seed: Annotated[int, typer.Option(help="Scene seed.")] = 0,
    record: Annotated[
        Path | None, typer.Option(help="Write a rerun recording (.rrd) here.")
    ] = None,
    max_steps: Annotated[int, typer.Option(help="Step limit per primitive.")] = 200,
    robot: Annotated[
        str,
        typer.Option(
            help="Sim robot.type: sim (= sim-gripper), sim-panda or sim-xarm7 (the arms)."
        ),
    ] = "sim",
    skill: Annotated[
        str | None,
        typer.Option(
            help="Run acquired gaps as this skill preset's trials do (its median_gaps, "
            "axis_locked); default: each on its axis within its farthest accepted travel."
        ),
    ] = None,
    store: StoreOpt = None,
) -> None:
    """Execute a task's primitive plan with a trained policy on the sim; print per-primitive
    outcomes."""
    # heavy: torch, LeRobot and MuJoCo (several s), not for `insight --help`
    from insight.acquisition.runtime import checkpoint_runner
    from insight.acquisition.skill import load_skill
    from insight.acquisition.task_plan import run_task_plan

    st = get_store(store)
    cfg = load_skill(skill) if skill else None
    known = checkpoint_runner(str(st.root), checkpoint, cfg, max_steps=max_steps)
    result = run_task_plan(known, task, seed=seed, record=record, robot=robot)
    for o in result.primitives:  # a home step or a gap has no learned progress
        prog = "-" if o.final_progress is None else f"{o.final_progress:.2f}"
        typer.echo(
            f"{o.label:28s} {o.ended_by:16s} {o.steps:4d} steps  progress {prog:>5s}  "
            f"{'done' if o.truth_done else 'not done'}"
        )
    if result.error:
        typer.echo(f"stopped: {result.error}")
    typer.echo(
        f"task {task} seed {seed}: "
        f"{'success' if result.truth_success and not result.error else 'failure'}"
    )
    if record:
        typer.echo(f"recording: {record}")
