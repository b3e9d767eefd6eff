"""Entry point: `insight --help`. Each stage registers its commands here."""

from __future__ import annotations

import typer

from insight.cli import store as store_cli
from insight.cli.up import up

app = typer.Typer(
    name="insight",
    help="InSight: self-guided skill acquisition via steerable VLAs.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)
app.add_typer(store_cli.app, name="store")
app.command("lineage")(store_cli.lineage)
from insight.cli.ingest import ingest as _ingest  # noqa: E402
app.command("ingest")(_ingest)
app.command("up")(up)
from insight.cli.robot import app as robot_app  # noqa: E402
app.add_typer(robot_app, name="robot")
from insight.cli import sim as sim_cli  # noqa: E402
app.add_typer(sim_cli.app, name="sim")
from insight.cli.segment import segment as _segment  # noqa: E402
app.command("segment")(_segment)
from insight.cli import train as train_cli  # noqa: E402
app.command("train")(train_cli.train)
app.command("run-plan")(train_cli.run_plan)
from insight.cli import demo as demo_cli  # noqa: E402
app.command("flywheel")(demo_cli.flywheel)
app.command("demo")(demo_cli.demo)


def main() -> None:
    app()


if __name__ == "__main__":
    main()
