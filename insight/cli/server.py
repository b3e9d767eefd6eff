"""Which Prefect server a command's flows run on: `PREFECT_API_URL` when set, else the one a running
`insight up` wrote down (`$PREFECT_HOME/api-url`, auth from `$INSIGHT_API_AUTH_STRING` or
`$PREFECT_HOME/api-auth-string`), else Prefect's temporary server (10-70 s to start)."""

from __future__ import annotations

import os
import urllib.request
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import typer

from insight.cli.up import AUTH_FILE, URL_FILE
from insight.settings import settings


def running_server() -> tuple[str, str] | None:
    """(API URL, auth string) of a live `insight up`, or None (none written down, or it is gone)."""
    from prefect.settings import PREFECT_HOME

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
    """Run the flows started inside on the running server, if there is one."""
    from prefect.settings import PREFECT_API_AUTH_STRING, PREFECT_API_URL, temporary_settings

    found = (
        None if PREFECT_API_URL.value() else running_server()
    )  # set: env, profile or a test harness
    if found is None:
        yield
        return
    url, auth = found
    typer.echo(f"flow runs on {url.removesuffix('/api')} (insight up)", err=True)
    os.environ.update(
        PREFECT_API_URL=url, PREFECT_API_AUTH_STRING=auth
    )  # for worker processes (Dask)
    with temporary_settings({PREFECT_API_URL: url, PREFECT_API_AUTH_STRING: auth}):
        yield
