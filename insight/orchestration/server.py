"""The project's Prefect server: `insight up` runs one (UI included) and serves the deployments;
every other command runs its flows on it when one is up (`prefect_api`).

The server is locked to this machine's browser: Basic auth on the API (Prefect's
`server.api.auth_string`, generated once into `$PREFECT_HOME/api-auth-string`), CSRF tokens on
state-changing requests, CORS only for the UI's own origin, and a Host check (a DNS-rebinding
page reaches 127.0.0.1 under a foreign Host name; Prefect has no setting for that, so the app runs
inside Starlette's TrustedHostMiddleware here). An automation marks runs whose heartbeats stopped
(a killed process) `Crashed`.
"""

from __future__ import annotations

import os
import secrets
import signal
import subprocess
import sys
import time
import urllib.request
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from datetime import timedelta
from pathlib import Path

from prefect import serve as prefect_serve
from prefect.automations import Automation
from prefect.client.schemas.objects import StateType
from prefect.events.actions import ChangeFlowRunState
from prefect.events.schemas.automations import EventTrigger, Posture
from prefect.events.schemas.events import ResourceSpecification
from prefect.settings import (
    PREFECT_API_AUTH_STRING,
    PREFECT_API_URL,
    PREFECT_HOME,
    get_current_settings,
    temporary_settings,
)

from insight.orchestration.cleanup import crash_orphaned_task_runs
from insight.orchestration.task_runners import ensure_gpu_limit
from insight.settings import settings

CRASH_AUTOMATION = "insight: crash runs that stopped sending heartbeats"
HOST = "127.0.0.1"
ALLOWED_HOSTS = (HOST, "localhost")
AUTH_FILE = "api-auth-string"
URL_FILE = (
    "api-url"  # written while `insight up` runs; other commands use that server (prefect_api)
)


def _wait_healthy(url: str, proc: subprocess.Popen, timeout_s: float = 120.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(
                f"prefect server exited with code {proc.returncode} before becoming healthy"
            )
        try:
            with urllib.request.urlopen(f"{url}/health", timeout=2) as r:
                if r.status == 200:
                    return
        except OSError:
            pass
        time.sleep(0.5)
    raise RuntimeError(f"prefect server not healthy at {url} after {timeout_s:.0f}s")


def stored_auth_string(prefect_home: Path) -> str:
    """`insight:<random>` kept in `<PREFECT_HOME>/api-auth-string` (0600), created on first use."""
    path = prefect_home / AUTH_FILE
    if not path.is_file():
        prefect_home.mkdir(parents=True, exist_ok=True)
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "w") as f:
            f.write(f"insight:{secrets.token_urlsafe(24)}")
    text = path.read_text().strip()
    if ":" not in text:
        raise ValueError(
            f"{path}: expected an auth string USER:PASSWORD, got {len(text)} chars without ':'"
        )
    return text


def server_env(port: int, auth: str) -> dict[str, str]:
    """Prefect settings for the server process (and, for the client half, everything it starts)."""
    origins = ",".join(f"http://{h}:{port}" for h in ALLOWED_HOSTS)
    return dict(
        os.environ,
        PREFECT_SERVER_ANALYTICS_ENABLED="false",
        DO_NOT_TRACK="1",
        PREFECT_SERVER_UI_SHOW_PROMOTIONAL_CONTENT="false",
        PREFECT_UI_API_URL=f"http://{HOST}:{port}/api",
        PREFECT_SERVER_API_AUTH_STRING=auth,
        PREFECT_API_AUTH_STRING=auth,
        PREFECT_SERVER_API_CSRF_PROTECTION_ENABLED="true",
        PREFECT_CLIENT_CSRF_SUPPORT_ENABLED="true",
        PREFECT_SERVER_API_CORS_ALLOWED_ORIGINS=origins,
    )


def ensure_crash_automation() -> None:
    """A run whose process was killed stays RUNNING; every flow run sends a heartbeat each
    `flows.heartbeat_frequency` s, so mark one CRASHED after three missed heartbeats
    (Prefect's zombie recipe)."""
    try:
        Automation.read(name=CRASH_AUTOMATION)  # type: ignore[unused-coroutine]  # sync here
        return
    except ValueError:  # not there yet
        pass
    every = get_current_settings().flows.heartbeat_frequency or 180
    Automation(
        name=CRASH_AUTOMATION,
        trigger=EventTrigger(
            after={"prefect.flow-run.heartbeat"},
            expect={
                "prefect.flow-run.heartbeat",
                "prefect.flow-run.Completed",
                "prefect.flow-run.Failed",
                "prefect.flow-run.Cancelled",
                "prefect.flow-run.Crashed",
            },
            match=ResourceSpecification({"prefect.resource.id": ["prefect.flow-run.*"]}),
            for_each={"prefect.resource.id"},
            posture=Posture.Proactive,
            threshold=1,
            within=timedelta(seconds=3 * every + 30),
        ),
        actions=[
            ChangeFlowRunState(
                state=StateType.CRASHED,
                message=f"no heartbeat for {3 * every + 30} s: its process is gone",
            )
        ],
    ).create()


def _serve_api(port: int) -> None:
    """The server process: Prefect's app (API, UI, services) behind a Host check."""
    # heavy: Prefect's server app (~1-4 s), only in `insight up`'s child process, not in the
    # commands that import this module for prefect_api
    import uvicorn
    from prefect.server.api.server import create_app
    from starlette.middleware.trustedhost import TrustedHostMiddleware

    app = TrustedHostMiddleware(create_app(final=True), allowed_hosts=list(ALLOWED_HOSTS))
    uvicorn.run(app, host=HOST, port=port, log_level="warning")


def run_server(
    port: int,
    *,
    serve: bool = True,
    pause_on_exit: bool = False,
    auth_string: str | None = None,
    echo: Callable[[str], None] = print,
) -> None:
    """Start the server on 127.0.0.1 (a child process) and serve all deployments until Ctrl-C.

    Schedules and pauses set in the UI are kept across restarts (insight.flows.schedules)."""
    signal.signal(signal.SIGINT, signal.default_int_handler)  # even if started with SIGINT ignored
    home = Path(PREFECT_HOME.value())
    auth = auth_string or stored_auth_string(home)
    api = f"http://{HOST}:{port}/api"
    server = subprocess.Popen(
        [sys.executable, "-m", "insight.orchestration.server", str(port)],
        env=server_env(port, auth),
        start_new_session=True,
    )
    try:
        _wait_healthy(api, server)
        where = "--auth-string" if auth_string else f"{home / AUTH_FILE}"
        (home / URL_FILE).write_text(api)
        echo(f"Prefect UI: http://{HOST}:{port}  (API {api}; auth string in {where})")
        os.environ.update(PREFECT_API_URL=api, PREFECT_API_AUTH_STRING=auth)  # flow subprocesses
        with temporary_settings({PREFECT_API_URL: api, PREFECT_API_AUTH_STRING: auth}):
            ensure_gpu_limit(api)  # one GPU task (training, GPU policy server) at a time
            ensure_crash_automation()
            if crashed := crash_orphaned_task_runs():
                echo(f"marked {crashed} task run(s) of ended flow runs Crashed")
            if serve:
                # layering (orchestration sits below flows) and heavy: the deployments load every
                # flow module; only when serving (the other commands use prefect_api alone)
                from insight.flows.deployments import build_deployments
                from insight.flows.schedules import keep_user_state

                deployments = build_deployments()
                keep_user_state(deployments)
                echo(f"serving {len(deployments)} deployment(s); Ctrl-C to stop")
                prefect_serve(
                    *deployments, print_starting_message=False, pause_on_shutdown=pause_on_exit
                )
            else:
                server.wait()
    except KeyboardInterrupt:
        pass
    finally:
        (home / URL_FILE).unlink(missing_ok=True)
        if server.poll() is None:
            os.killpg(server.pid, signal.SIGINT)
            try:
                server.wait(20)
            except subprocess.TimeoutExpired:
                os.killpg(server.pid, signal.SIGKILL)
        echo("stopped")


def running_server() -> tuple[str, str] | None:
    """(API URL, auth string) of a live `insight up`, or None (none written down, or it is gone)."""
    home = Path(PREFECT_HOME.value())
    try:
        url = (home / URL_FILE).read_text().strip()
        given = settings().api_auth_string
        auth = given.get_secret_value() if given else (home / AUTH_FILE).read_text().strip()
        with urllib.request.urlopen(f"{url}/health", timeout=2) as r:
            return (url, auth) if r.status == 200 else None
    except OSError:  # no file, or a stale one from a killed `insight up`
        return None


@contextmanager
def prefect_api() -> Iterator[None]:
    """Run the flows started inside on the server `PREFECT_API_URL` names, else on the one a
    running `insight up` wrote down (`$PREFECT_HOME/api-url`, auth from INSIGHT_API_AUTH_STRING or
    `$PREFECT_HOME/api-auth-string`), else on Prefect's temporary server (10-70 s to start)."""
    found = None if PREFECT_API_URL.value() else running_server()  # set: env, profile or a harness
    if found is None:
        yield
        return
    url, auth = found
    print(f"flow runs on {url.removesuffix('/api')} (insight up)", file=sys.stderr)
    os.environ.update(PREFECT_API_URL=url, PREFECT_API_AUTH_STRING=auth)  # for Dask workers
    with temporary_settings({PREFECT_API_URL: url, PREFECT_API_AUTH_STRING: auth}):
        yield


if __name__ == "__main__":
    _serve_api(int(sys.argv[1]))
