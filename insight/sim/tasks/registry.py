"""Task registry over `tasks/*.yaml` on the config search path: names, specs, instruction lookup,
env factory."""

from __future__ import annotations

import difflib
import re
from functools import lru_cache
from pathlib import Path

from insight.config import PresetError, list_presets, preset_files, preset_path
from insight.schemas import TaskSpec
from insight.sim.env import SimEnv
from insight.sim.panda_env import PandaEnv, XArm7Env
from insight.sim.tasks.config import TaskConfig, load_task_file

KIND = "tasks"


def list_tasks() -> list[str]:
    return list_presets(KIND)


def task_files() -> dict[str, Path]:
    """name -> YAML file of every task on the config search path, in search order."""
    return preset_files(KIND)


def task_path(name: str) -> Path:
    return preset_path(KIND, name, "sim task")


@lru_cache(maxsize=64)
def _load(path: Path, mtime: float, robot: str | None) -> TaskConfig:
    cfg = load_task_file(path, robot)
    if cfg.name != path.stem:
        raise PresetError(
            f"{path}: field name: {cfg.name!r} must match the file name {path.stem!r}"
        )
    unknown = sorted(set(cfg.robots) - set(SIM_ROBOTS))
    if unknown:
        known = ", ".join(SIM_ROBOTS)
        raise PresetError(f"{path}: field robots: unknown sim robot {unknown[0]!r} ({known})")
    return cfg


def load_task_config(name_or_path: str | Path, robot: str | None = None) -> TaskConfig:
    """A task by registry name, or any YAML file path (for custom tasks outside configs/), as
    loaded for sim robot `robot` (its `robots` variant merged in, if the task has one)."""
    p = Path(name_or_path)
    path = p if p.suffix in (".yaml", ".yml") else task_path(str(name_or_path))
    if not path.is_file():
        raise FileNotFoundError(f"task file not found: {path}")
    return _load(path.resolve(), path.stat().st_mtime, robot)


def load_task_spec(name: str) -> TaskSpec:
    return load_task_config(name).task_spec()


def _norm(text: str) -> str:
    return re.sub(r"[^a-z0-9 ]", "", text.lower()).strip()


def spec_for_instruction(text: str) -> TaskSpec | None:
    """The task whose instruction matches `text` (exactly after normalisation, else closely); of two
    with one instruction, the first on the search path."""
    by_text: dict[str, TaskSpec] = {}
    for path in task_files().values():
        spec = load_task_config(path).task_spec()
        by_text.setdefault(_norm(spec.instruction), spec)
    key = _norm(text)
    if key in by_text:
        return by_text[key]
    close = difflib.get_close_matches(key, list(by_text), n=1, cutoff=0.85)
    return by_text[close[0]] if close else None


DEFAULT_TASK = "pick_place"


# the floating mocap gripper; the Franka Panda arm; the UFactory xArm7 arm (the xArm twin's)
SIM_ROBOTS = ("gripper", "panda", "xarm7")


def make_env(
    task_name: str | Path | None = None,
    *,
    task: str | Path | None = None,
    robot: str = "gripper",
    **opts,
):
    """`SimEnv` for a task name or YAML path (`task=` is an alias, for robot configs), with the
    floating gripper (`robot="gripper"`), the Panda arm (`robot="panda"`, a `PandaEnv`) or the
    xArm7 arm (`robot="xarm7"`, an `XArm7Env`).

    opts go to SimEnv: width, height, cameras, limits, control_hz, finger_limit_solref.
    """
    if task_name is not None and task is not None and str(task_name) != str(task):
        raise ValueError(f"make_env got two tasks: {task_name!r} and task={task!r}")
    if robot not in SIM_ROBOTS:
        raise ValueError(f"sim robot must be one of {', '.join(SIM_ROBOTS)}, got {robot!r}")
    cls = {"gripper": SimEnv, "panda": PandaEnv, "xarm7": XArm7Env}[robot]
    return cls(load_task_config(task_name or task or DEFAULT_TASK, robot), **opts)
