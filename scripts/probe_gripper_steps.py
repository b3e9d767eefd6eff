"""How each step of a task's plan ends on a trained policy, and what the gripper and hand do
meanwhile (diagnosis of gripper steps that run to their limit).

    .venv/bin/python scripts/probe_gripper_steps.py --store S --checkpoint twist-policy@v1 \
        --task twist --seeds 900000 900006

From `reset(seed)` and home, every step of the task's own plan runs on the policy (learned
termination, acquired gaps on their axis as skills run them, no VLM; "return to home" is the
robot's routine). Per step: how it ended and after how many steps, the gripper state at its
start and end, the mean gripper command, the largest gripper change a step over its last 10
steps, the hand's mean travel a step over them, and the last predicted progress.
`--no-gripper-rest` runs without the runner's gripper rest end (`gripper_travel=None`).
"""

from __future__ import annotations

import argparse
from functools import partial

import numpy as np

from insight.schemas import HOME_STEP
from insight.sim.tasks.registry import load_task_config, make_env


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", required=True)
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument("--task", default="twist")
    ap.add_argument("--skill", help="skill preset whose gap settings apply (default: --task)")
    ap.add_argument("--no-gripper-rest", action="store_true")
    ap.add_argument(
        "--seeds", type=int, nargs=2, default=(900000, 900006), metavar=("FIRST", "END")
    )
    a = ap.parse_args()

    import insight.policy.runner as runner_mod
    from insight.acquisition.runtime import checkpoint_runner
    from insight.acquisition.skill import load_skill

    if a.no_gripper_rest:  # the runner's call site passes no gripper_travel: default it off
        runner_mod.run_primitive = partial(runner_mod.run_primitive, gripper_travel=None)
    rolls: list = []
    skill = load_skill(a.skill or a.task)  # acquired gaps run as its trials run them
    runner = checkpoint_runner(a.store, a.checkpoint, skill, on_rollout=rolls.append)
    size = runner.policy.image_size or 64
    env = make_env(a.task, width=size, height=size)
    labels = [step.label for step in load_task_config(a.task).plan]
    for seed in range(*a.seeds):
        env.reset(seed)
        obs = env.home()
        print(f"seed {seed}:", flush=True)
        for label in labels:
            if label == HOME_STEP:
                obs = env.home()
                continue
            rolls.clear()
            _, obs = runner(env, label, obs, None)
            r = rolls[-1]
            g = r.states[:, 6]
            dg = np.abs(np.diff(g[-11:])).max(initial=0.0)
            hand = np.linalg.norm(np.diff(r.states[-11:, :3], axis=0), axis=1)
            cmd = float(r.actions[:, 6].mean()) if len(r.actions) else float("nan")
            print(
                f"  {label:40s} {r.outcome.ended_by:>15s}/{r.outcome.steps:<3d} gripper "
                f"{g[0]:.2f}->{g[-1]:.2f} command {cmd:5.2f} | last 10: gripper change "
                f"<= {dg:.4f}/step, hand {1000 * hand.mean() if len(hand) else 0:.2f} mm/step "
                f"| progress {r.outcome.final_progress:5.2f} | done "
                f"{env.is_primitive_done(label)}",
                flush=True,
            )
    env.close()


if __name__ == "__main__":
    main()
