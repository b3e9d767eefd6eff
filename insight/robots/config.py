"""Robot configs: the `robot.type` names, camera presets, and reading a robot preset.

Building a robot from one is `insight.robot_factory.make_robot` (above robots and sim)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from insight.config import load_preset

# sim: the floating mocap gripper (what shipped checkpoints and the README figures used), also
# named sim-gripper; sim-panda: the Franka Panda arm in the same scene (insight/sim/panda_env.py);
# sim-xarm7: the UFactory xArm7 arm (insight/sim/xarm7_model.py), the xArm twin's.
SIM_TYPES = {"sim": "gripper", "sim-gripper": "gripper", "sim-panda": "panda", "sim-xarm7": "xarm7"}
ROBOT_TYPES = (*SIM_TYPES, "xarm")
CAMERA_PRESETS = {"64x64": (64, 64), "224x224": (224, 224)}  # (width, height); 64x64 the default


def sim_robot(robot_type: str) -> str:
    """The `make_env` robot ("gripper" | "panda" | "xarm7") of a sim `robot.type`; anything else
    is an error naming the choices."""
    if robot_type not in SIM_TYPES:
        raise ValueError(f"sim robot must be one of {', '.join(SIM_TYPES)}, got {robot_type!r}")
    return SIM_TYPES[robot_type]


def is_sim(config: Mapping[str, Any]) -> bool:
    """A simulated robot (its scene is built from a task, so it takes `task=`)."""
    return config.get("type") in SIM_TYPES


def builds_scene(config: Mapping[str, Any]) -> bool:
    """A robot whose scene is built from a task (`task=`): a sim robot or the xArm SDK twin."""
    return is_sim(config) or (config.get("type") == "xarm" and bool(config.get("twin")))


def camera_size(cfg: Mapping[str, Any]) -> tuple[int, int]:
    """(width, height) from `camera: 64x64 | 224x224` or from `width`/`height` naming a preset."""
    if "camera" in cfg:
        name = str(cfg["camera"])
        if name not in CAMERA_PRESETS:
            raise ValueError(
                f"robot camera must be one of {', '.join(CAMERA_PRESETS)}, got {name!r}"
            )
        if ("width" in cfg or "height" in cfg) and (
            cfg.get("width"),
            cfg.get("height"),
        ) != CAMERA_PRESETS[name]:
            raise ValueError(f"robot camera {name} contradicts width/height in the same config")
        return CAMERA_PRESETS[name]
    size = (cfg.get("width", 64), cfg.get("height", 64))
    if size not in CAMERA_PRESETS.values():
        raise ValueError(
            f"robot camera size {size[0]}x{size[1]} is not a preset: use camera: "
            f"{' or '.join(CAMERA_PRESETS)}"
        )
    return size


def load_robot_config(name_or_path: str | Path) -> dict[str, Any]:
    """A preset name (`configs/robot/<name>.yaml`) or a path to a YAML file (`extends:` either
    way; a missing file or unknown name is a PresetError naming it)."""
    return load_preset("robot", str(name_or_path))
