"""A skill preset's `schedule:` becomes its flywheel deployment's schedule; `insight up` creates
runs from it, does not pause on exit, keeps schedules and toggles set through the API on restart,
and runs stage commands started in another shell (`insight ingest`) on its server."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from insight.config import PresetError, load_preset
from insight.flows.schedules import PRESET_SLUG, is_preset, skill_schedule
from tests.flows.test_up import _basic, _free_port, _req, csrf


def _skill_dir(tmp_path: Path, schedule: str) -> Path:
    import yaml

    d = tmp_path / "configs"
    (d / "skills").mkdir(parents=True)
    preset = dict(load_preset("skills", "flip"), name="nightly")
    (d / "skills" / "nightly.yaml").write_text(yaml.safe_dump(preset) + f"schedule: {schedule}\n")
    return d


@pytest.mark.parametrize(
    ("schedule", "message"),
    [
        ("{cron: '61 * * * *'}", "schedule: Invalid cron string"),
        ("{interval: 60, cron: '0 3 * * *'}", "schedule: give exactly one of cron or interval"),
        (
            "{cron: '0 3 * * *', timezone: Mars/Olympus}",
            "schedule.timezone: unknown timezone 'Mars/Olympus'",
        ),
        ("{every: 60}", "schedule.every: Extra inputs are not permitted"),
    ],
)
def test_bad_schedule_is_one_line(tmp_path, monkeypatch, schedule, message):
    monkeypatch.setenv("INSIGHT_CONFIG_PATH", str(_skill_dir(tmp_path, schedule)))
    with pytest.raises(PresetError, match="^skill 'nightly': ") as e:
        skill_schedule("nightly")
    assert message in str(e.value) and "\n" not in str(e.value)


def _wait(fn, what: str, timeout_s: float = 150):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if (v := fn()) is not None:
                return v
        except (
            OSError,
            ValueError,
            KeyError,
            TypeError,
            AssertionError,
        ):  # not up, or not there yet
            pass
        time.sleep(1)
    raise TimeoutError(f"timed out waiting for {what}")


@pytest.mark.slow
def test_up_schedules_runs_and_keeps_schedules_across_restart(tmp_path):
    port = _free_port()
    base = f"http://127.0.0.1:{port}/api"
    env = dict(
        os.environ,
        PREFECT_HOME=str(tmp_path / "prefect"),
        INSIGHT_HOME=str(tmp_path / "store"),
        INSIGHT_CONFIG_PATH=str(_skill_dir(tmp_path, "{interval: 3600}")),
    )
    for k in ("PREFECT_API_URL", "PREFECT_API_AUTH_STRING", "INSIGHT_API_AUTH_STRING"):
        env.pop(k, None)
    auth_file = tmp_path / "prefect" / "api-auth-string"

    def start() -> subprocess.Popen:
        return subprocess.Popen(
            [sys.executable, "-m", "insight.cli.main", "up", "--port", str(port)],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            start_new_session=True,
        )

    def stop(proc: subprocess.Popen) -> str:
        os.killpg(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=60)
        assert proc.returncode == 0, out
        return out

    def api(path: str, data=None, method: str | None = None):
        auth = {"Authorization": _basic(auth_file.read_text())}
        status, _, body = _req(
            f"{base}{path}", data, method, **auth, **csrf(base.removesuffix("/api"), auth)
        )
        assert status < 300, (status, body)
        return json.loads(body) if body else None

    def deployment():
        return api("/deployments/name/flywheel/nightly")

    proc = start()
    try:
        dep = _wait(deployment, "flywheel/nightly")
        (sched,) = dep["schedules"]
        assert (
            sched["slug"] == f"{PRESET_SLUG}: every 1 h"  # what the UI names it
            and sched["active"]
            and sched["schedule"]["interval"] == 3600
        )
        runs = _wait(
            lambda: (
                api("/flow_runs/filter", {"flow_runs": {"deployment_id": {"any_": [dep["id"]]}}})
                or None
            ),
            "a scheduled run",
        )
        assert runs[0]["auto_scheduled"] and runs[0]["state"]["type"] == "SCHEDULED"
        assert runs[0]["parameters"] == {"skill": "nightly"}
        assert dep["parameter_openapi_schema"]["properties"]["max_trials"]["description"]
        # a stage command in another shell runs its flow on this server, not on a temporary one
        cli = [sys.executable, "-m", "insight.cli.main"]
        subprocess.run(
            [
                *cli,
                "sim",
                "record",
                "--task",
                "pick_place",
                "--episodes",
                "1",
                "--out",
                str(tmp_path / "demos"),
                "--width",
                "32",
                "--height",
                "32",
            ],
            env=env,
            check=True,
        )
        ingest = subprocess.run(
            [*cli, "ingest", str(tmp_path / "demos"), "-d", "demos"],
            env=env,
            text=True,
            capture_output=True,
        )
        assert (
            ingest.returncode == 0
            and f"flow runs on http://127.0.0.1:{port} (insight up)" in ingest.stderr
        )
        (run,) = api("/flow_runs/filter", {"flows": {"name": {"any_": ["ingest"]}}})
        assert run["state"]["type"] == "COMPLETED"
        # what a user does in the UI: pause the preset's schedule, add one of their own
        api(f"/deployments/{dep['id']}/schedules/{sched['id']}", {"active": False}, "PATCH")
        api(
            f"/deployments/{dep['id']}/schedules",
            [{"schedule": {"cron": "0 4 * * *"}, "active": True}],
        )
        before = deployment()["updated"]
    finally:
        stop(proc)
    proc = start()
    try:
        dep = _wait(
            lambda: d if (d := deployment())["updated"] != before else None, "re-applied deployment"
        )
        assert dep["paused"] is False  # not paused on the previous exit
        by_slug = {"preset" if is_preset(s["slug"]) else s["slug"]: s for s in dep["schedules"]}
        assert set(by_slug) == {"preset", None}, dep["schedules"]
        assert (
            by_slug["preset"]["active"] is False
            and by_slug[None]["schedule"]["cron"] == "0 4 * * *"
        )
    finally:
        stop(proc)


def test_the_preset_schedule_is_named_by_when_it_runs():
    from insight.flows.schedules import ScheduleConfig

    cron = ScheduleConfig(cron="0 3 * * *", timezone="Europe/Berlin")
    assert cron.label == "skill-preset: cron 0 3 * * * (Europe/Berlin)"
    assert ScheduleConfig(interval=90).label == "skill-preset: every 90 s"
    assert is_preset(cron.label) and is_preset(PRESET_SLUG) and not is_preset("nightly-extra")
    assert not is_preset(None)
