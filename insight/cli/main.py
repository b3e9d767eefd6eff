"""Entry point: `insight --help`. Each stage registers its commands here."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from insight import __version__
from insight.cli import demo as demo_cli
from insight.cli import sim as sim_cli
from insight.cli import store as store_cli
from insight.cli import train as train_cli
from insight.cli.ingest import ingest
from insight.cli.quiet import silence_third_party
from insight.cli.robot import app as robot_app
from insight.cli.segment import segment
from insight.cli.up import up
from insight.config import prepend_config_dirs

app = typer.Typer(
    name="insight",
    help="InSight: self-guided skill acquisition via steerable VLAs.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"insight {__version__}")
        raise typer.Exit()


@app.callback()
def options(
    config_dir: Annotated[
        list[Path] | None,
        typer.Option(
            "--config-dir",
            exists=True,
            file_okay=False,
            metavar="DIR",
            help="Dir with tasks/, skills/, ingest/, policy/, ... searched before "
            "$INSIGHT_CONFIG_PATH and the packaged configs/ (repeatable).",
        ),
    ] = None,
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_version, is_eager=True, help="Print the version and exit."
        ),
    ] = False,
    verbose: Annotated[
        bool,
        typer.Option(
            "--verbose", help="Keep third-party progress bars, FFmpeg notes and library warnings."
        ),
    ] = False,
) -> None:
    """InSight: self-guided skill acquisition via steerable VLAs."""
    if not verbose:
        silence_third_party()
    if config_dir:
        prepend_config_dirs(config_dir)


app.command("demo")(demo_cli.demo)
app.add_typer(sim_cli.app, name="sim")
app.command("ingest")(ingest)
app.command("segment")(segment)
app.command("train")(train_cli.train)
app.command("run-plan")(train_cli.run_plan)
app.command("flywheel")(demo_cli.flywheel)
app.add_typer(robot_app, name="robot")
app.add_typer(store_cli.app, name="store")
app.command("lineage")(store_cli.lineage)
app.command("up")(up)


def main() -> None:
    app()


if __name__ == "__main__":
    main()
