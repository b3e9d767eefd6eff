"""Random commands through XArmEnv on the xArm SDK twin, as an untrained policy sends them.

    .venv/bin/python scripts/twin_stress.py [--episodes 15] [--joint-speed RAD_S]

Per episode: 100 steps of wandering EE deltas (a new one every 10 steps, 30% of them zero, the
gripper toggled at random), then home. Counts the episodes that end in a fault (a pose jump or a
TCP out of the box: SafetyError; a stalled home: HomeBlocked). `--joint-speed` replaces the
xArm7's IK joint speed caps by one value (3.14 = the xArm's rated 180 deg/s).
"""

from __future__ import annotations

import argparse
import dataclasses
import logging

import numpy as np

from insight.robot_factory import make_robot
from insight.sim import panda_env


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=15)
    ap.add_argument("--joint-speed", type=float, default=None)
    a = ap.parse_args()
    logging.disable(logging.WARNING)  # the safety clip logs every clipped random action
    if a.joint_speed is not None:
        speed = np.full(7, a.joint_speed)
        panda_env.XArm7Env.ARM = dataclasses.replace(panda_env.XARM7, velocity=speed)
    faults = []
    for seed in range(a.episodes):
        env = make_robot("xarm-twin", task="flip")
        rng = np.random.default_rng(seed)
        try:
            env.reset(seed)
            for k in range(100):
                if k % 10 == 0:
                    act = rng.normal(0, 1, 7) * np.array([0.008, 0.008, 0.008, 0.05, 0.05, 0.05, 0])
                    act[6] = float(rng.random() < 0.5)
                    if rng.random() < 0.3:
                        act[:6] = 0
                env.step(act.astype(np.float32))
            env.home()
        except Exception as e:  # noqa: BLE001 - a fault is what this counts
            faults.append(f"seed {seed}: {type(e).__name__}: {e}")
        finally:
            env.close()
    print("\n".join(faults))
    print(f"{len(faults)} of {a.episodes} episodes ended in a fault")


if __name__ == "__main__":
    main()
