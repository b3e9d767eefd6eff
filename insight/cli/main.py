"""Entry point: `insight --help`. Each stage registers its commands here."""

from __future__ import annotations

import typer

from insight.cli import demo as demo_cli
from insight.cli import sim as sim_cli
from insight.cli import store as store_cli
from insight.cli import train as train_cli
from insight.cli.ingest import ingest
from insight.cli.robot import app as robot_app
from insight.cli.segment import segment
from insight.cli.up import up

app = typer.Typer(
    name="insight",
    help="InSight: self-guided skill acquisition via steerable VLAs.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)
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
