"""Does a plain push clear the panel after a policy's approach and lowering? (sweep diagnosis)

    .venv/bin/python scripts/probe_sweep_push.py --store S --checkpoint scoop-primitives-policy@v1 \
        --seeds 900000 900020 [--push 0.14]

From `reset(seed)` and home, the policy runs "move gripper above the rocks" and "lower gripper"
(learned termination, no VLM); then the hand moves `--push` m along +y, and again from the same
seed along -y, in 1 cm steps with the gripper held, and settles 10 steps. Prints, per direction,
how many seeds ended with the task done and each rock's y offset from the panel's centre (cm).
"""

from __future__ import annotations

import argparse

import numpy as np

from insight.acquisition.runtime import checkpoint_runner
from insight.acquisition.skill import load_skill
from insight.sim.tasks.registry import make_env

STEP_M = 0.01


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", required=True)
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument(
        "--seeds", type=int, nargs=2, default=(900000, 900020), metavar=("FIRST", "END")
    )
    ap.add_argument("--push", type=float, default=0.14, help="m along y")
    a = ap.parse_args()

    runner = checkpoint_runner(a.store, a.checkpoint, load_skill("sweep"))
    size = runner.policy.image_size or 64
    env = make_env("sweep", width=size, height=size)
    names = (env.model.body(i).name for i in range(env.model.nbody))
    rocks = [n for n in names if n.startswith("panel_debris")]
    for sign in (1, -1):
        cleared = 0
        for seed in range(*a.seeds):
            env.reset(seed)
            obs = env.home()
            for label in ("move gripper above the rocks", "lower gripper"):
                _, obs = runner(env, label, obs, None)
            grip = float(env.gripper_command)
            for i in range(round(a.push / STEP_M) + 10):
                action = np.zeros(7, np.float32)
                action[1] = sign * STEP_M if i < round(a.push / STEP_M) else 0.0
                action[6] = grip
                env.step(action)
            centre = env.site_pos("panel")
            ys = [round(float(env.body_pose(r)[0][1] - centre[1]) * 100, 1) for r in rocks]
            cleared += env.is_success()
            print(f"{sign:+d}y seed {seed}: {'cleared' if env.is_success() else 'left   '} {ys}")
        print(f"{sign:+d}y: cleared {cleared}/{a.seeds[1] - a.seeds[0]}", flush=True)
    env.close()


if __name__ == "__main__":
    main()
