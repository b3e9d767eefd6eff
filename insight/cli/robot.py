"""`insight robot check` / `insight robot record`: the real arm (xArm) from the terminal."""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import cv2
import numpy as np
import typer

from insight.cli.common import user_errors
from insight.robots.cameras import CameraError
from insight.robots.config import load_robot_config
from insight.robots.recorder import DemoRecorder
from insight.robots.teach import record_teach_demo
from insight.robots.xarm import SafetyError, XArmConfig, XArmEnv, XArmError
from insight.schemas.dataset import slug

app = typer.Typer(
    help="Real robot (UFactory xArm): check the cell, record demos by hand-guiding.",
    no_args_is_help=True,
)

ConfigOpt = Annotated[str, typer.Option("--config", "-c", help="Robot preset name or YAML path.")]
IpOpt = Annotated[str | None, typer.Option("--ip", help="Override the config's controller IP.")]


def _robot_errors(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Hardware errors (arm, cameras, safety) print one line and exit 2, like user errors."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except (XArmError, CameraError, SafetyError) as e:
            typer.echo(f"error: {e}", err=True)
            raise typer.Exit(2) from None

    return user_errors(wrapper)


def _xarm_raw(config: str, ip: str | None) -> dict[str, Any]:
    raw = load_robot_config(config)
    if raw.get("type") != "xarm":
        raise ValueError(
            f"robot config {config!r} has type {raw.get('type')!r}; these commands need type: xarm"
        )
    if ip:
        raw["ip"] = ip
    return raw


def _xarm_config(config: str, ip: str | None) -> XArmConfig:
    raw = _xarm_raw(config, ip)
    raw.pop("twin", None)
    return XArmConfig.parse(raw)


def _open_xarm(config: str, ip: str | None, *, enable_motion: bool = True) -> XArmEnv:
    """The arm the config names: a real controller, or the SDK twin (`twin:`), both `XArmEnv`."""
    raw = _xarm_raw(config, ip)
    if raw.get("twin"):
        from insight.sim.xarm_twin import make_twin_env

        return make_twin_env(raw, enable_motion=enable_motion)
    return XArmEnv(XArmConfig.parse(raw), enable_motion=enable_motion)


def run_check(env: XArmEnv, out_dir: Path) -> list[str]:
    """Report pose, gripper, limits and controller codes; save one frame per camera. Moves
    nothing."""
    pos, rpy = env.read_pose()
    c = env.config
    lo, hi = np.asarray(c.workspace_mm.min), np.asarray(c.workspace_mm.max)
    inside = bool(np.all(pos * 1000 >= lo) and np.all(pos * 1000 <= hi))
    lines = [
        f"pose: x,y,z = {_shown(pos * 1000)} mm  roll,pitch,yaw = {_shown(np.rad2deg(rpy))} deg",
        f"gripper: {env.read_gripper():.2f} (0 open .. 1 closed)",
        "controller: " + " ".join(f"{k}={v}" for k, v in env.controller_status().items()),
        f"workspace_mm: {lo.tolist()} .. {hi.tolist()}  (TCP {'inside' if inside else 'OUTSIDE'})",
        f"caps: {c.max_tcp_speed_mm_s} mm/s, {c.max_rot_speed_deg_s} deg/s at {c.control_hz} Hz; "
        f"home {list(c.home_mm_deg)}",
    ]
    out_dir.mkdir(parents=True, exist_ok=True)
    for name, cam in env.cameras.items():
        frame = cam.read()
        path = out_dir / f"{name}.png"
        cv2.imwrite(str(path), cv2.cvtColor(frame.image, cv2.COLOR_RGB2BGR))
        h, w = frame.image.shape[:2]
        lines.append(f"camera {name}: {w}x{h} -> {path}")
    return lines


@app.command()
@_robot_errors
def check(
    config: ConfigOpt = "xarm",
    ip: IpOpt = None,
    out: Annotated[Path, typer.Option("--out", help="Where camera frames are saved.")] = Path(
        "robot_check"
    ),
) -> None:
    """Print pose, limits and controller state; save a frame from each camera. Moves nothing."""
    with _open_xarm(config, ip, enable_motion=False) as env:
        for line in run_check(env, out):
            typer.echo(line)


def _slug(text: str) -> str:
    return slug(text, sep="_", max_len=48, default="demo")


@app.command()
@_robot_errors
def record(
    task: Annotated[str, typer.Option("--task", help="Language instruction of the demo.")],
    out: Annotated[Path, typer.Option("--out", help="Directory for the MCAP file.")] = Path(
        "demos"
    ),
    task_name: Annotated[str | None, typer.Option(help="Task id (default: from --task).")] = None,
    seconds: Annotated[
        float | None, typer.Option(help="Stop after this long (default: Ctrl-C).")
    ] = None,
    config: ConfigOpt = "xarm",
    ip: IpOpt = None,
) -> None:
    """Hand-guide the arm in teach mode; sample at the control rate; Ctrl-C ends a valid MCAP."""
    cfg = _xarm_config(config, ip)
    name = task_name or _slug(task)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{name}_{len(list(out.glob(f'{name}_*.mcap'))):04d}.mcap"
    max_frames = None if seconds is None else max(1, int(seconds * cfg.control_hz))
    with _open_xarm(config, ip) as env:
        typer.echo(f"teach mode: guide the arm; Ctrl-C to finish -> {path}")
        with DemoRecorder(
            path,
            task=task,
            control_hz=cfg.control_hz,
            metadata={"task_name": name, "seed": "", "robot": "xarm"},
        ) as rec:
            frames = record_teach_demo(env, rec, max_frames=max_frames)
    typer.echo(f"wrote {path} ({frames} frames at {cfg.control_hz} Hz)")


def _shown(values: np.ndarray) -> list[float]:
    """Rounded to 0.1 for a person to read (a reading of -0.04 shows as 0.0, not -0.0)."""
    return (np.round(values, 1) + 0.0).tolist()
