"""`make_robot(config)`: the one place that turns `robot.type` into a `RobotEnv` (it sits above
`insight.robots` and `insight.sim`, the two kinds of robot it builds)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from insight.robots.base import RobotEnv
from insight.robots.config import ROBOT_TYPES, SIM_TYPES, camera_size, load_robot_config
from insight.robots.xarm import XArmEnv
from insight.sim import make_env
from insight.sim.xarm_twin import make_twin_env


def make_robot(config: Mapping[str, Any] | str, **backend_kwargs: Any) -> RobotEnv:
    """Build the robot named by `config["type"]` (a mapping, preset name or YAML path).

    `backend_kwargs` go to the backend constructor (for the xarm backend: `api_factory`,
    `camera_factory`, `clock`, `sleep`, `enable_motion`; see `XArmEnv`; with `twin:` set,
    `task` and `enable_motion`, see `insight.sim.xarm_twin`).
    """
    cfg = dict(load_robot_config(config) if isinstance(config, str) else config)
    kind = cfg.get("type")
    if kind == "xarm" and cfg.get("twin"):  # the SDK twin: XArmEnv on a simulated controller
        return make_twin_env(cfg, **backend_kwargs)
    if kind == "xarm":
        return XArmEnv(cfg, **backend_kwargs)
    if kind in SIM_TYPES:
        width, height = camera_size(cfg)
        for k in ("type", "camera", "width", "height"):
            cfg.pop(k, None)
        return make_env(**cfg, width=width, height=height, robot=SIM_TYPES[kind], **backend_kwargs)
    raise ValueError(f"robot.type must be one of {', '.join(ROBOT_TYPES)}, got {kind!r}")
