"""`insight up`: server on 127.0.0.1 with the UI, deployments listed through the API, clean stop."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import pytest


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get(url: str, data: dict | None = None):
    req = urllib.request.Request(url, data=json.dumps(data).encode() if data is not None else None,
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=5) as r:
        return r.status, r.read()


@pytest.mark.slow
def test_up_serves_ui_and_deployments(tmp_path):
    from insight.flows.deployments import build_deployments

    expected = {f"{d.flow_name}/{d.name}" for d in build_deployments(skip_missing=False)}
    assert "flywheel/flip" in expected and "ingest/default" in expected
    port = _free_port()
    env = dict(os.environ, PREFECT_HOME=str(tmp_path / "prefect"), INSIGHT_HOME=str(tmp_path / "store"))
    env.pop("PREFECT_API_URL", None)
    proc = subprocess.Popen([sys.executable, "-m", "insight.cli.main", "up", "--port", str(port)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 150
        names: set[str] = set()
        while time.monotonic() < deadline:
            try:
                status, _ = _get(f"{base}/api/health")
                _, body = _get(f"{base}/api/deployments/filter", {})
                _, flows = _get(f"{base}/api/flows/filter", {})
                flow_names = {f["id"]: f["name"] for f in json.loads(flows)}
                names = {f"{flow_names.get(d['flow_id'])}/{d['name']}" for d in json.loads(body)}
                if status == 200 and expected <= names:
                    break
            except OSError:
                pass
            time.sleep(1)
        assert expected and expected <= names, f"deployments seen: {names}, expected {expected}"
        status, page = _get(base + "/")
        assert status == 200 and b"<html" in page.lower()
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=60)
    assert proc.returncode == 0, out
    assert "stopped" in out
    with pytest.raises(OSError):
        _get(f"{base}/api/health")
