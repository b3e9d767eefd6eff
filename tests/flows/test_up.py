"""`insight up`: server on 127.0.0.1 with the UI, deployments listed through the API, clean stop;
the API wants the auth string, a CSRF token on writes, the UI's own origin and Host."""

from __future__ import annotations

import base64
import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from insight.orchestration.server import CRASH_AUTOMATION


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _req(url: str, data: dict | None = None, method: str | None = None, **headers: str):
    """(status, headers, body); HTTP errors are returned, not raised."""
    req = urllib.request.Request(
        url,
        data=json.dumps(data).encode() if data is not None else None,
        headers={"Content-Type": "application/json", **headers},
        method=method,
    )
    try:
        with urllib.request.urlopen(req, timeout=5) as r:
            return r.status, r.headers, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.headers, e.read()


def _basic(auth: str) -> str:
    return "Basic " + base64.b64encode(auth.encode()).decode()


@pytest.mark.slow
def test_up_serves_ui_and_deployments_behind_auth_csrf_cors_and_host(tmp_path):
    from insight.flows.deployments import build_deployments

    expected = {f"{d.flow_name}/{d.name}" for d in build_deployments(skip_missing=False)}
    assert "flywheel/flip" in expected and "ingest/default" in expected
    port = _free_port()
    env = dict(
        os.environ, PREFECT_HOME=str(tmp_path / "prefect"), INSIGHT_HOME=str(tmp_path / "store")
    )
    for k in ("PREFECT_API_URL", "PREFECT_API_AUTH_STRING", "INSIGHT_API_AUTH_STRING"):
        env.pop(k, None)
    proc = subprocess.Popen(
        [sys.executable, "-m", "insight.cli.main", "up", "--port", str(port)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    base = f"http://127.0.0.1:{port}"
    auth_file = Path(tmp_path / "prefect" / "api-auth-string")
    try:
        deadline = time.monotonic() + 150
        names: set[str] = set()
        while time.monotonic() < deadline:
            try:
                if auth_file.is_file():
                    auth = {"Authorization": _basic(auth_file.read_text())}
                    _, _, body = _req(
                        f"{base}/api/deployments/filter", {}, **auth, **csrf(base, auth)
                    )
                    _, _, flows = _req(f"{base}/api/flows/filter", {}, **auth, **csrf(base, auth))
                    flow_names = {f["id"]: f["name"] for f in json.loads(flows)}
                    names = {
                        f"{flow_names.get(d['flow_id'])}/{d['name']}" for d in json.loads(body)
                    }
                    if expected <= names:
                        break
            except (OSError, ValueError, KeyError, TypeError):
                pass
            time.sleep(1)
        assert expected and expected <= names, f"deployments seen: {names}, expected {expected}"
        assert oct(auth_file.stat().st_mode & 0o777) == "0o600"
        _, _, autos = _req(f"{base}/api/automations/filter", {}, **auth, **csrf(base, auth))
        (crash,) = [a for a in json.loads(autos) if a["name"] == CRASH_AUTOMATION]
        assert (
            crash["actions"][0]["state"] == "CRASHED" and crash["trigger"]["within"] == 3 * 180 + 30
        )
        status, _, page = _req(base + "/")
        assert status == 200 and b"<html" in page.lower()
        assert _req(f"{base}/api/health")[0] == 200  # probes need no auth
        # a page in the browser knows none of: the auth string, a CSRF token, our Host name
        assert _req(f"{base}/api/flows/filter", {})[0] in (401, 403)
        token = f"{base}/api/csrf-token?client=page"
        assert (
            _req(token)[0] == 401 and _req(token, Authorization=_basic("insight:guess"))[0] == 401
        )
        assert _req(f"{base}/api/flows/filter", {}, **auth)[0] == 403  # no CSRF token
        assert _req(f"{base}/api/health", Host=f"evil.example:{port}")[0] == 400  # DNS rebinding
        pre = dict(Origin="http://evil.example", **{"Access-Control-Request-Method": "POST"})
        status, headers, _ = _req(f"{base}/api/flows/filter", method="OPTIONS", **pre)
        assert headers.get("access-control-allow-origin") in (None, "")
        ui = dict(Origin=base, **{"Access-Control-Request-Method": "POST"})
        assert (
            _req(f"{base}/api/flows/filter", method="OPTIONS", **ui)[1][
                "access-control-allow-origin"
            ]
            == base
        )
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=60)
    assert proc.returncode == 0, out
    assert "stopped" in out and auth_file.read_text() not in out
    with pytest.raises(OSError):
        urllib.request.urlopen(f"{base}/api/health", timeout=2)


def csrf(base: str, auth: dict[str, str]) -> dict[str, str]:
    _, _, body = _req(f"{base}/api/csrf-token?client=test-up", **auth)
    return {"Prefect-Csrf-Token": json.loads(body)["token"], "Prefect-Csrf-Client": "test-up"}
