"""`insight up`: a local Prefect server (UI included) plus the project's deployments, one command
(the server itself: insight.orchestration.server)."""

from __future__ import annotations

import typer


def up(
    port: int = typer.Option(4200, help="Port for the Prefect API and UI."),
    serve: bool = typer.Option(True, help="Serve the project's deployments."),
    pause_on_exit: bool = typer.Option(
        False,
        "--pause-on-exit",
        help="Pause every deployment (and so its schedules) when stopping.",
    ),
    auth_string: str | None = typer.Option(
        None,
        "--auth-string",
        envvar="INSIGHT_API_AUTH_STRING",
        help="API Basic auth USER:PASSWORD "
        "(default: generated once into $PREFECT_HOME/api-auth-string).",
    ),
) -> None:
    """Start a Prefect server on 127.0.0.1 and serve all deployments; Ctrl-C stops both.

    Schedules and pauses set in the UI are kept across restarts (insight.flows.schedules)."""
    if auth_string is not None and ":" not in auth_string:
        raise typer.BadParameter("expected USER:PASSWORD", param_hint="--auth-string")
    # heavy: Prefect (~1-2 s), only for `insight up`; at top it loaded Prefect for `insight --help`
    from insight.orchestration.server import run_server

    run_server(
        port, serve=serve, pause_on_exit=pause_on_exit, auth_string=auth_string, echo=typer.echo
    )
