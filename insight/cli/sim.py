"""`insight sim record|play|tasks`: scripted demos to MCAP, and rollouts a person can watch."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from insight.cli.common import user_errors
from insight.config import CONFIG_ROOT

app = typer.Typer(
    help="MuJoCo simulation: tasks, scripted demo recording, rollout playback.",
    no_args_is_help=True,
)
console = Console()


@app.command("tasks")
@user_errors
def tasks() -> None:
    """List the sim tasks on the config search path with their plans and where each comes from."""
    # heavy: MuJoCo (~200 ms, the task schema checks object builders), not for `insight --help`
    from insight.sim.tasks.registry import load_task_config, task_files

    table = Table("task", "kind", "instruction", "plan")
    table.add_column("from", overflow="fold")
    for name, path in sorted(task_files().items()):
        cfg = load_task_config(path)
        where = "configs/ (packaged)" if path.parent.parent == CONFIG_ROOT else str(path)
        table.add_row(name, cfg.kind, cfg.instruction, " → ".join(s.label for s in cfg.plan), where)
    console.print(table)


@app.command("record")
@user_errors
def record(
    task: str = typer.Option(
        ..., "--task", help="Task name (see `insight sim tasks`) or a task YAML path."
    ),
    episodes: int = typer.Option(50, "--episodes", min=1, help="Successful demos to write."),
    out: Path = typer.Option(..., "--out", help="Directory for the .mcap files."),
    seed: int = typer.Option(0, "--seed", help="First seed; episode i uses seed + i (+ retries)."),
    robot: str = typer.Option(
        "sim",
        "--robot",
        help="Sim robot.type: sim (= sim-gripper), sim-panda or sim-xarm7 (the arms).",
    ),
    width: int = typer.Option(64, help="Camera width."),
    height: int = typer.Option(64, help="Camera height."),
    max_attempts: int | None = typer.Option(
        None,
        min=1,
        show_default=False,
        help="Give up after this many rollouts (default: 2x episodes).",
    ),
) -> None:
    """Record scripted demos (oracle rollouts for acquisition tasks) as one MCAP each; failures are
    dropped."""
    from insight.sim.recording import record_demos  # heavy: MuJoCo, renderer, MCAP writer (~0.5 s)

    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("failed {task.fields[failed]}"),
        TimeRemainingColumn(),
    )
    with Progress(*columns, console=console) as bar:
        job = bar.add_task(f"{task}", total=episodes, failed=0)
        summary = record_demos(
            task,
            episodes,
            out,
            seed=seed,
            robot=robot,
            width=width,
            height=height,
            max_attempts=max_attempts,
            on_progress=lambda kept, failed: bar.update(job, completed=kept, failed=failed),
        )
    console.print(
        f"wrote {summary.kept} demo(s) to {out}; {summary.failed} failed rollout(s) discarded"
    )


@app.command("play")
@user_errors
def play(
    task: str = typer.Option(..., "--task", help="Task name or task YAML path."),
    seed: int = typer.Option(
        0, "--seed", help="Seed of the rollout (object placement, script jitter)."
    ),
    out: Path = typer.Option(None, "--out", help=".mp4, .gif or .rrd (default <task>_<seed>.mp4)."),
    size: int = typer.Option(160, help="Camera resolution for the video (square)."),
) -> None:
    """Render one scripted rollout (scene and wrist camera side by side)."""
    # heavy: MuJoCo and the renderer (~0.5 s); the sim commands each import their own part
    from insight.sim.scripted import run_scripted
    from insight.sim.tasks.registry import make_env
    from insight.sim.video import write_rollout

    out = out or Path(f"{Path(task).stem}_{seed}.mp4")
    if out.suffix not in (".mp4", ".gif", ".rrd"):
        raise ValueError(f"--out {out}: unsupported format {out.suffix!r} (use .mp4, .gif or .rrd)")
    env = make_env(task, width=size, height=size)
    frames: list[tuple[np.ndarray, dict[str, np.ndarray], np.ndarray]] = []
    rollout = run_scripted(env, seed, on_step=lambda o, a: frames.append((o.state, o.images, a)))
    labels = [""] * rollout.num_frames
    for seg in rollout.segments:
        labels[seg.start_frame : seg.end_frame] = [seg.label] * (seg.end_frame - seg.start_frame)
    write_rollout(out, frames, labels, fps=env.control_hz, name=env.task.name)
    env.close()
    verdict = "[green]success[/green]" if rollout.success else "[red]failure[/red]"
    console.print(f"{env.task.name} seed {seed}: {verdict}, {rollout.num_frames} steps -> {out}")
