"""Screenshots of the Prefect UI as `insight up` serves it (docs/figures/ui/*.png).

    .venv/bin/python scripts/ui_screenshots.py [--out docs/figures/ui] [--workdir DIR]

On a scratch store and PREFECT_HOME it:
1. starts `insight up` with one extra skill preset, `nightly` (flip plus
   `schedule: {cron: "0 3 * * *", timezone: Europe/Berlin}`), waits for `flywheel/nightly` and the
   first run its schedule creates, and adds a schedule of its own through the API (as the UI's
   "+ Schedule" does);
2. stops `insight up` and starts it again, checks through the API that both schedules are still
   there and the deployment is not paused;
3. imports the shipped base (`assets/bases/flip`) and runs `insight train pp-seg --steps 2 --out
   ui-policy` in another process, which runs its flow on that server and publishes the checkpoint
   `ui-policy@v1` with its lineage artifact `checkpoint-ui-policy`;
4. saves PNGs of the deployment page after the restart, Upcoming tab: both schedules and the runs
   they created (`deployment-schedules.png`), one run the preset's cron created, due at 03:00
   (`scheduled-run.png`) and the checkpoint's lineage table (`checkpoint-lineage.png`). Times show
   in the schedule's timezone (the browser's is set to it). About 2-5 minutes on 2 cores.

Optional extra, not installed by ./dev or CI: Chromium (`apt-get install -y chromium` on Debian,
or `--chromium PATH`). The UI asks for the API's Basic auth once and keeps it in localStorage, which
`--screenshot` alone cannot fill in, so Chromium runs headless with its DevTools port and is driven
over the DevTools protocol (websockets, a Prefect dependency): the auth string goes into
localStorage, then each page is opened and captured once the text it is meant to show has rendered
(a page that never shows it is an error, not a blank PNG).
"""

from __future__ import annotations

import argparse
import asyncio
import base64
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from datetime import datetime
from pathlib import Path
from zoneinfo import ZoneInfo

ROOT = Path(__file__).resolve().parent.parent
SCHEDULE = {"cron": "0 3 * * *", "timezone": "Europe/Berlin"}
USER_SCHEDULE = {"interval": 21600}  # 6 h: the "extra schedule set in the UI"
CHECKPOINT = "ui-policy"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait(fn, what: str, timeout_s: float = 240.0, every_s: float = 1.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if (v := fn()) is not None:
                return v
        except (OSError, ValueError, KeyError, IndexError):  # not up / not there yet
            pass
        time.sleep(every_s)
    raise TimeoutError(f"timed out after {timeout_s:.0f} s waiting for {what}")


class Api:
    """The `insight up` API with its Basic auth and CSRF token."""

    def __init__(self, port: int, auth_file: Path) -> None:
        self.base, self.auth_file = f"http://127.0.0.1:{port}/api", auth_file

    def auth(self) -> str:
        return self.auth_file.read_text().strip()

    def __call__(self, path: str, data=None, method: str | None = None):
        headers = {
            "Content-Type": "application/json",
            "Authorization": "Basic " + base64.b64encode(self.auth().encode()).decode(),
        }
        if data is not None or method not in (None, "GET"):
            with urllib.request.urlopen(
                urllib.request.Request(
                    f"{self.base}/csrf-token?client=ui-screenshots", headers=headers
                ),
                timeout=10,
            ) as r:
                token = json.loads(r.read())["token"]
            headers |= {"Prefect-Csrf-Token": token, "Prefect-Csrf-Client": "ui-screenshots"}
        req = urllib.request.Request(
            self.base + path,
            data=json.dumps(data).encode() if data is not None else None,
            headers=headers,
            method=method,
        )
        with urllib.request.urlopen(req, timeout=10) as r:
            body = r.read()
        return json.loads(body) if body else None


class Up:
    """`insight up` as a child process (its own session, stopped with SIGINT like Ctrl-C)."""

    def __init__(self, port: int, env: dict[str, str], log: Path) -> None:
        self.port, self.env, self.log = port, env, log
        self.proc: subprocess.Popen | None = None

    def start(self) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "insight.cli.main", "up", "--port", str(self.port)],
            cwd=ROOT,
            env=self.env,
            stdout=self.log.open("a"),
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )

    def stop(self) -> None:
        if self.proc is None or self.proc.poll() is not None:
            return
        os.killpg(self.proc.pid, signal.SIGINT)
        try:
            self.proc.wait(90)
        except subprocess.TimeoutExpired:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()


def write_skill(configs: Path) -> None:
    import yaml

    from insight.config import load_preset

    (configs / "skills").mkdir(parents=True, exist_ok=True)
    preset = dict(load_preset("skills", "flip"), name="nightly", schedule=SCHEDULE)
    (configs / "skills" / "nightly.yaml").write_text(yaml.safe_dump(preset, sort_keys=False))


# ------------------------------------------------------------------ Chromium over DevTools
class Browser:
    def __init__(self, exe: str, workdir: Path, size: tuple[int, int]) -> None:
        self.port = free_port()
        self.proc = subprocess.Popen(
            [
                exe,
                "--headless=new",
                "--no-sandbox",  # root in a container
                "--disable-gpu",
                "--hide-scrollbars",
                f"--window-size={size[0]},{size[1]}",
                f"--remote-debugging-port={self.port}",
                f"--user-data-dir={workdir / 'chromium-profile'}",
                "about:blank",
            ],
            stdout=subprocess.DEVNULL,
            stderr=(workdir / "chromium.log").open("w"),
            start_new_session=True,
        )
        self.size = size
        self._id = 0

    def page_ws(self) -> str:
        def pages():
            with urllib.request.urlopen(f"http://127.0.0.1:{self.port}/json/list", timeout=2) as r:
                found = [t for t in json.loads(r.read()) if t["type"] == "page"]
            return found[0]["webSocketDebuggerUrl"] if found else None

        return wait(pages, "Chromium's DevTools port", timeout_s=60, every_s=0.5)

    def close(self) -> None:
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)

    async def _call(self, ws, method: str, **params):
        self._id += 1
        mid = self._id
        await ws.send(json.dumps({"id": mid, "method": method, "params": params}))
        while True:
            msg = json.loads(await ws.recv())
            if msg.get("id") == mid:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})

    async def _eval(self, ws, expr: str):
        res = await self._call(ws, "Runtime.evaluate", expression=expr, returnByValue=True)
        return res.get("result", {}).get("value")

    async def shoot(
        self,
        origin: str,
        auth: str,
        shots: list[tuple[str, list[str], Path, int]],
        settle_s: float,
        timezone: str,
    ) -> None:
        """Open each (url, texts it must show, png, viewport width) and capture it."""
        import websockets

        async with websockets.connect(self.page_ws(), max_size=64 * 2**20) as ws:
            await self._call(ws, "Page.enable")
            await self._call(ws, "Emulation.setTimezoneOverride", timezoneId=timezone)
            await self._call(ws, "Page.navigate", url=origin + "/")
            await asyncio.sleep(2)
            token = base64.b64encode(auth.encode()).decode()
            await self._eval(ws, f"localStorage.setItem('prefect-password', {token!r})")
            for url, needles, png, width in shots:
                await self._call(
                    ws,
                    "Emulation.setDeviceMetricsOverride",
                    width=width,
                    height=self.size[1],
                    deviceScaleFactor=1,
                    mobile=False,
                )
                await self._call(ws, "Page.navigate", url=url)
                deadline = time.monotonic() + 90
                while True:
                    text = await self._eval(ws, "document.body ? document.body.innerText : ''")
                    if text and all(n in text for n in needles):
                        break
                    if time.monotonic() > deadline:
                        missing = [n for n in needles if n not in (text or "")]
                        raise RuntimeError(
                            f"{url}: the page did not show {missing} within 90 s "
                            f"(it shows: {(text or '<blank>')[:300]!r})"
                        )
                    await asyncio.sleep(1)
                await asyncio.sleep(settle_s)  # let charts and relative times finish drawing
                shot = await self._call(ws, "Page.captureScreenshot", format="png")
                png.write_bytes(base64.b64decode(shot["data"]))
                print(f"wrote {png} ({url})", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "figures" / "ui")
    ap.add_argument("--workdir", type=Path, help="Scratch dir (default: a new temp dir, removed).")
    ap.add_argument("--chromium", default=None, help="Chromium binary (default: found on PATH).")
    ap.add_argument("--port", type=int, default=None, help="Port for insight up (default: free).")
    ap.add_argument("--settle", type=float, default=3.0, help="Seconds to wait before a capture.")
    args = ap.parse_args()

    exe = args.chromium or next(
        (p for n in ("chromium", "chromium-browser", "google-chrome") if (p := shutil.which(n))),
        None,
    )
    if exe is None:
        sys.exit("error: no Chromium found (apt-get install -y chromium, or --chromium PATH)")
    work = args.workdir or Path(tempfile.mkdtemp(prefix="insight-ui-"))
    work.mkdir(parents=True, exist_ok=True)
    args.out.mkdir(parents=True, exist_ok=True)
    port = args.port or free_port()
    env = dict(
        os.environ,
        PREFECT_HOME=str(work / "prefect"),
        INSIGHT_HOME=str(work / "store"),
        INSIGHT_CONFIG_PATH=str(work / "configs"),
        HF_HUB_OFFLINE="1",
        MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"),
    )
    for k in ("PREFECT_API_URL", "PREFECT_API_AUTH_STRING", "INSIGHT_API_AUTH_STRING"):
        env.pop(k, None)
    write_skill(work / "configs")
    api = Api(port, work / "prefect" / "api-auth-string")
    up = Up(port, env, work / "insight-up.log")
    print(f"scratch dir {work}; insight up log {up.log}", flush=True)

    def deployment():
        return api("/deployments/name/flywheel/nightly")

    def preset_run():
        """The first run the preset's cron created (03:00 in its timezone), or None."""
        dep_id = deployment()["id"]
        runs = api(
            "/flow_runs/filter",
            {"flow_runs": {"deployment_id": {"any_": [dep_id]}}, "sort": "START_TIME_ASC"},
        )
        tz = ZoneInfo(SCHEDULE["timezone"])
        for r in runs:
            at = datetime.fromisoformat(r["expected_start_time"]).astimezone(tz)
            if r["auto_scheduled"] and (at.hour, at.minute) == (3, 0):
                return r
        return None

    try:
        up.start()
        dep = wait(deployment, "flywheel/nightly (first start)")
        wait(preset_run, "a run created by the preset's schedule")
        api(f"/deployments/{dep['id']}/schedules", [{"schedule": USER_SCHEDULE, "active": True}])
        before = deployment()["updated"]
        print("first start: schedule and its run are there; restarting insight up", flush=True)
        up.stop()
        up.start()
        dep = wait(
            lambda: d if (d := deployment())["updated"] != before else None,
            "flywheel/nightly re-applied by the restart",
        )
        kinds = sorted(
            "cron" if s["schedule"].get("cron") else "interval" for s in dep["schedules"]
        )
        if kinds != ["cron", "interval"] or dep["paused"]:
            sys.exit(f"error: after the restart the schedules are {dep['schedules']}")
        print("after the restart: preset cron and the added interval kept, not paused", flush=True)

        cli = [sys.executable, "-m", "insight.cli.main"]
        subprocess.run(
            [*cli, "store", "import", str(ROOT / "assets" / "bases" / "flip")],
            cwd=ROOT,
            env=env,
            check=True,
        )
        subprocess.run(
            [*cli, "train", "pp-seg", "--steps", "2", "--out", CHECKPOINT],
            cwd=ROOT,
            env=env,
            check=True,
        )
        (art,) = api(
            "/artifacts/filter", {"artifacts": {"key": {"any_": [f"checkpoint-{CHECKPOINT}"]}}}
        )
        run = wait(preset_run, "the preset schedule's run after the restart")
        origin = f"http://127.0.0.1:{port}"
        shots = [
            (
                f"{origin}/deployments/deployment/{dep['id']}?tab=Upcoming",
                ["nightly", "Schedules", "skill-preset", "Every 6 hours", "03:00:00 AM"],
                args.out / "deployment-schedules.png",
                1400,
            ),
            (
                f"{origin}/runs/flow-run/{run['id']}",
                [run["name"], "Scheduled", "03:00:00 AM"],
                args.out / "scheduled-run.png",
                1400,
            ),
            (
                f"{origin}/artifacts/artifact/{art['id']}",
                [f"checkpoint-{CHECKPOINT}", "pp-seg@v1", "final loss"],
                args.out / "checkpoint-lineage.png",
                2500,  # the table is wide: every lineage column in view
            ),
        ]
        browser = Browser(exe, work, (1400, 900))
        try:
            asyncio.run(browser.shoot(origin, api.auth(), shots, args.settle, SCHEDULE["timezone"]))
        finally:
            browser.close()
    finally:
        up.stop()
        if args.workdir is None:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
