"""`insight ingest`: MCAP recordings -> a new dataset version (via the Prefect flow by default)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from insight.cli.common import StoreOpt, get_store, user_errors
from insight.ingest.errors import IngestFailed
from insight.ingest.pipeline import IngestReport, collect_inputs, ingest_files
from insight.ingest.profile import load_profile
from insight.schemas.dataset import check_name

console = Console(stderr=True)


def _show(report: IngestReport) -> None:
    table = Table("file", "outcome", "frames", "episode", "error", title=f"ingest {report.dataset}")
    for row in report.rows():
        style = "red" if row["error"] else None
        table.add_row(*row.values(), style=style)
    console.print(table)


@user_errors
def ingest(
    inputs: Annotated[list[Path], typer.Argument(help="MCAP files and/or directories of them.")],
    dataset: Annotated[
        str, typer.Option("--dataset", "-d", help="Dataset name to publish a version of.")
    ],
    profile: Annotated[
        str, typer.Option(help="Topic-mapping profile: a name in configs/ingest or a YAML path.")
    ] = "insight",
    fps: Annotated[int | None, typer.Option(help="Dataset fps (default: the profile's).")] = None,
    strict: Annotated[
        bool, typer.Option("--strict", help="Fail the run if any file is bad.")
    ] = False,
    task: Annotated[
        str | None, typer.Option(help="Task instruction for every file (overrides the profile).")
    ] = None,
    prefect: Annotated[
        bool,
        typer.Option(
            "--prefect/--no-prefect",
            help="Run as the Prefect flow `ingest` (cached, retriable, in the UI).",
        ),
    ] = True,
    store: StoreOpt = None,
) -> None:
    """Ingest teleop MCAP recordings into a versioned LeRobot v3 dataset; bad files are skipped."""
    check_name(dataset)  # fail fast on a bad name, profile or input before starting Prefect
    load_profile(profile)
    collect_inputs(inputs)
    st = get_store(store)
    st.ensure_writable()
    root = st.root
    try:
        if not prefect:
            report = ingest_files(
                inputs,
                dataset,
                store=root,
                profile=profile,
                fps=fps,
                strict=strict,
                task=task,
                show_progress=True,
            )
        else:  # heavy: Prefect (~1-2 s), only with --prefect
            from insight.flows.ingest import ingest as ingest_flow
            from insight.orchestration.server import prefect_api

            with prefect_api():
                report = ingest_flow(
                    inputs=[str(p) for p in inputs],
                    dataset=dataset,
                    profile=profile,
                    fps=fps,
                    strict=strict,
                    task=task,
                    store=str(root),
                )
    except IngestFailed as e:
        if e.report is not None:
            _show(e.report)
        raise
    _show(report)
    bad = report.count("failed", "rejected")
    console.print(
        f"[bold green]published {report.ref}[/]: {report.count('decoded', 'cached')} episode(s), "
        f"{report.num_frames} frame(s); {bad} file(s) skipped"
    )
