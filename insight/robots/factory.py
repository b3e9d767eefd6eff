"""`make_robot(config)`: the one place that turns `robot.type` into a `RobotEnv`."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from insight.config import load_preset, load_yaml
from insight.robots.base import RobotEnv

ROBOT_TYPES = ("sim", "xarm")


def load_robot_config(name_or_path: str | Path) -> dict[str, Any]:
    """A preset name (`configs/robot/<name>.yaml`) or a path to a YAML file."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.is_file():
        if not p.is_file():
            raise FileNotFoundError(f"robot config {p} does not exist")
        return load_yaml(p)
    return load_preset("robot", str(name_or_path))


def make_robot(config: Mapping[str, Any] | str, **backend_kwargs: Any) -> RobotEnv:
    """Build the robot named by `config["type"]` (a mapping, preset name or YAML path).

    `backend_kwargs` go to the backend constructor (for the xarm backend: `api_factory`,
    `camera_factory`, `clock`, `sleep`, `enable_motion`; see `XArmEnv`).
    """
    cfg = dict(load_robot_config(config) if isinstance(config, str) else config)
    kind = cfg.get("type")
    if kind == "xarm":
        from insight.robots.xarm import XArmEnv

        return XArmEnv(cfg, **backend_kwargs)
    if kind == "sim":
        from insight.sim import make_env  # written by the sim stage; imported only when used

        cfg.pop("type")
        return make_env(**cfg, **backend_kwargs)
    raise ValueError(f"robot.type must be one of {', '.join(ROBOT_TYPES)}, got {kind!r}")
