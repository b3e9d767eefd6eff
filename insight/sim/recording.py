"""Record scripted demonstrations as MCAP files, the way a teleop rig would (one file per demo)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from pydantic import BaseModel


class RecordingSummary(BaseModel):
    task: str
    out: str
    kept: int
    failed: int
    files: list[str]


def record_demos(
    task: str,
    episodes: int,
    out: Path,
    *,
    seed: int = 0,
    robot: str = "sim",
    width: int = 64,
    height: int = 64,
    max_attempts: int | None = None,
    on_progress: Callable[[int, int], None] | None = None,
) -> RecordingSummary:
    """Scripted rollouts (oracle solutions for acquisition tasks) from `seed` on; failures dropped,
    giving up after `max_attempts` rollouts (default 2x episodes).

    `robot` is a sim `robot.type` (`sim` = `sim-gripper`, the floating gripper; `sim-panda`, the
    Franka Panda arm); each file's metadata names it. Ground-truth primitive segments go to the
    `/insight/ground_truth` channel for scoring only.
    """
    from insight.robots.config import sim_robot
    from insight.robots.recorder import DemoRecorder
    from insight.sim.scripted import run_scripted
    from insight.sim.tasks.registry import make_env

    env = make_env(task, width=width, height=height, robot=sim_robot(robot))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    limit = max_attempts or 2 * episodes
    who = "oracle" if env.task.kind == "acquisition" else "demo"
    kept, failed, s, files = 0, 0, seed, []
    try:
        while kept < episodes and kept + failed < limit:
            path = out / f"{env.task.name}_{s:05d}.mcap"
            meta = {"task_name": env.task.name, "seed": s, "robot": robot, "scripted": who}
            with DemoRecorder(
                path, task=env.task.instruction, metadata=meta, control_hz=env.control_hz
            ) as rec:
                rollout = run_scripted(env, s, on_step=rec.write)
                if rollout.success:
                    rec.write_ground_truth(rollout.segments)
            if rollout.success:
                kept += 1
                files.append(str(path))
            else:
                path.unlink(missing_ok=True)
                failed += 1
            if on_progress:
                on_progress(kept, failed)
            s += 1
    finally:
        env.close()
    if kept < episodes:
        raise ValueError(
            f"only {kept} of {episodes} {task} demos succeeded within {limit} attempts"
        )
    return RecordingSummary(task=env.task.name, out=str(out), kept=kept, failed=failed, files=files)
