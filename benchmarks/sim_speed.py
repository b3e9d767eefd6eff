"""Env steps/s with both cameras vs raw physics + render of the same scene, same run.

The raw loop does exactly the physics substeps and camera renders an env step needs, with no
controller, safety clip or observation assembly: the ratio is the env's own overhead.

    .venv/bin/python benchmarks/sim_speed.py [--task pick_place] [--size 64] [--steps 300]
        [--robot gripper|panda|xarm7] [--twin]

With `--robot panda` the env step also runs the arm's differential IK (5 solves per step) and
its servos; the raw loop steps and renders the same arm scene with the servo targets held.
With `--twin` (robot xarm7, the twin's arm) the same actions also go through `XArmEnv` on the xArm
SDK twin (configs/robot/xarm-twin.yaml, its 64x64 cameras): SDK calls, controller and camera
stand-ins on top of the env; twin/env is that layer's cost.
"""

from __future__ import annotations

import argparse
import time

# isort: off
from insight.sim import make_env  # first: it picks the headless GL backend before mujoco loads
import mujoco
import numpy as np
# isort: on

from insight.sim.tasks.registry import SIM_ROBOTS


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="pick_place")
    ap.add_argument("--size", type=int, default=64)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--robot", default="gripper", choices=SIM_ROBOTS)
    ap.add_argument("--twin", action="store_true", help="also XArmEnv on the SDK twin (xarm7)")
    args = ap.parse_args()
    if args.twin and args.robot != "xarm7":
        ap.error("--twin times the xArm twin, whose arm is --robot xarm7")
    env = make_env(args.task, width=args.size, height=args.size, robot=args.robot)
    rng = np.random.default_rng(0)
    env.reset(0)
    actions = (
        rng.uniform(-1, 1, (args.steps, 7)) * [0.01, 0.01, 0.01, 0.05, 0.05, 0.05, 0.5]
        + np.r_[np.zeros(6), 0.5]
    )
    env.step(actions[0])  # warm the renderer
    t0 = time.perf_counter()
    for a in actions:
        env.step(a)
    env_rate = args.steps / (time.perf_counter() - t0)

    m, d = env.model, env.data
    renderer = mujoco.Renderer(m, args.size, args.size)
    t0 = time.perf_counter()
    for _ in range(args.steps):
        for _ in range(env.substeps):
            mujoco.mj_step(m, d)
        for cam in env.cameras:
            renderer.update_scene(d, camera=cam)
            renderer.render()
    raw_rate = args.steps / (time.perf_counter() - t0)

    t0 = time.perf_counter()
    for _ in range(args.steps):
        for _ in range(env.substeps):
            mujoco.mj_step(m, d)
    physics_rate = args.steps / (time.perf_counter() - t0)
    renderer.close()
    env.close()
    print(
        f"robot {args.robot}, task {args.task}, "
        f"cameras {list(env.cameras)} at {args.size}x{args.size}, "
        f"{env.substeps} substeps x {m.opt.timestep * 1000:g} ms per step"
    )
    print(
        f"env steps/s (2 cameras):            {env_rate:8.1f}  "
        f"({env_rate / env.control_hz:.1f}x real time)"
    )
    print(f"raw physics+render steps/s:         {raw_rate:8.1f}")
    print(f"env / raw ratio:                    {env_rate / raw_rate:8.2f}")
    print(f"raw physics only steps/s (no render): {physics_rate:6.1f}")
    if args.twin:
        twin_rate = _twin_rate(args.task, actions)
        print(f"XArmEnv on the twin steps/s:        {twin_rate:8.1f}")
        print(f"twin / env ratio:                   {twin_rate / env_rate:8.2f}")


def _twin_rate(task: str, actions: np.ndarray) -> float:
    import logging

    from insight.robot_factory import make_robot

    logging.disable(logging.WARNING)  # the safety clip logs every clipped random action
    env = make_robot("xarm-twin", task=task)
    env.reset(0)
    env.step(actions[0])
    t0 = time.perf_counter()
    for a in actions:
        env.step(a)
    rate = len(actions) / (time.perf_counter() - t0)
    env.close()
    return rate


if __name__ == "__main__":
    main()
