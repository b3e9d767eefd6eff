"""`insight up`: a local Prefect server (UI included) plus the project's deployments, one command."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import urllib.request

import typer


def _wait_healthy(url: str, proc: subprocess.Popen, timeout_s: float = 120.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"prefect server exited with code {proc.returncode} before becoming healthy")
        try:
            with urllib.request.urlopen(f"{url}/health", timeout=2) as r:
                if r.status == 200:
                    return
        except OSError:
            pass
        time.sleep(0.5)
    raise RuntimeError(f"prefect server not healthy at {url} after {timeout_s:.0f}s")


def up(
    port: int = typer.Option(4200, help="Port for the Prefect API and UI."),
    serve: bool = typer.Option(True, help="Serve the project's deployments."),
) -> None:
    """Start a Prefect server on 127.0.0.1 and serve all deployments; Ctrl-C stops both."""
    signal.signal(signal.SIGINT, signal.default_int_handler)  # even if started with SIGINT ignored
    api = f"http://127.0.0.1:{port}/api"
    env = dict(os.environ, PREFECT_SERVER_ANALYTICS_ENABLED="false", DO_NOT_TRACK="1",
               PREFECT_SERVER_UI_SHOW_PROMOTIONAL_CONTENT="false", PREFECT_UI_API_URL=api)
    server = subprocess.Popen(
        [sys.executable, "-m", "prefect", "server", "start", "--host", "127.0.0.1", "--port", str(port)],
        env=env, start_new_session=True,
    )
    try:
        _wait_healthy(api, server)
        typer.echo(f"Prefect UI: http://127.0.0.1:{port}  (API {api})")
        os.environ["PREFECT_API_URL"] = api  # for flow-run subprocesses the runner starts
        from insight.tasks.runners import ensure_gpu_limit

        ensure_gpu_limit(api)  # one GPU task (training, GPU policy server) at a time
        if serve:
            from prefect import serve as prefect_serve
            from prefect.settings import PREFECT_API_URL, temporary_settings

            from insight.flows.deployments import build_deployments

            with temporary_settings({PREFECT_API_URL: api}):  # settings were read at import
                deployments = build_deployments()
                typer.echo(f"serving {len(deployments)} deployment(s); Ctrl-C to stop")
                prefect_serve(*deployments, print_starting_message=False)
        else:
            server.wait()
    except KeyboardInterrupt:
        pass
    finally:
        if server.poll() is None:
            os.killpg(server.pid, signal.SIGINT)
            try:
                server.wait(20)
            except subprocess.TimeoutExpired:
                os.killpg(server.pid, signal.SIGKILL)
        typer.echo("stopped")
