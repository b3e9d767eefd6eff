"""Which seeds' retreat home undoes a task the plan had done, and the gripper then (diagnosis
of drawer_close trials "failed only on the retreat home").

    .venv/bin/python scripts/probe_retreat.py --store S --checkpoint drawer_close-policy@v1 \
        --task drawer_close --seeds 900000 900025

From `reset(seed)` and home, the task's plan runs on the policy (learned termination, acquired
gaps as the `--skill` preset's trials run them, no VLM); then `env.home()`. Prints each seed
whose task predicate held before the retreat and not after it: the hand's height where it first
failed, and the gripper's state and command, the hand's position and how far each finger stood
past its joint range as the retreat began; each seed whose rise was held back; then how many
ended with the task done.
"""

from __future__ import annotations

import argparse

import numpy as np

from insight.robots.base import HomeBlocked
from insight.schemas import HOME_STEP
from insight.sim.tasks.registry import load_task_config, make_env


def _past_range_cm(env) -> list[float]:
    """How far (cm) each finger's slide joint stands past its range: contact can force the soft
    joint limit (a finger caught inside a drawer the push shut on it)."""
    m, d = env.model, env.data
    out = []
    for name in ("finger_l", "finger_r"):
        j = m.joint(name)
        lo, hi = m.jnt_range[j.id]
        q = float(d.qpos[j.qposadr[0]])
        out.append(round(100 * max(0.0, q - float(hi), float(lo) - q), 1))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", required=True)
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument("--task", default="drawer_close")
    ap.add_argument("--skill", help="skill preset whose gap settings apply (default: --task)")
    ap.add_argument(
        "--seeds", type=int, nargs=2, default=(900000, 900025), metavar=("FIRST", "END")
    )
    ap.add_argument(
        "--finger-limit-solref",
        type=float,
        nargs=2,
        metavar=("TIMECONST", "DAMPRATIO"),
        help="stiffer finger joint limits than MuJoCo's default 0.02 1 (an experiment: the "
        "policy was trained with the default)",
    )
    a = ap.parse_args()

    from insight.acquisition.runtime import checkpoint_runner
    from insight.acquisition.skill import load_skill

    runner = checkpoint_runner(a.store, a.checkpoint, load_skill(a.skill or a.task))
    size = runner.policy.image_size or 64
    solref = tuple(a.finger_limit_solref) if a.finger_limit_solref else None
    env = make_env(a.task, width=size, height=size, finger_limit_solref=solref)
    task = load_task_config(a.task)
    labels = [step.label for step in task.plan]
    undone = stretched = blocked = succeeded = 0
    for seed in range(*a.seeds):
        env.reset(seed)
        obs = env.home()
        for label in labels:  # a "return to home" step is the robot's routine, as in trials
            obs = env.home() if label == HOME_STEP else runner(env, label, obs, None)[1]
        done, state, command = env.is_success(), env.gripper_state(), env.gripper_command
        start, past = env.tcp_pose()[0], _past_range_cm(env)
        lost: list[float] = []  # the hand's height at the first retreat step the task failed

        def act(action, lost=lost):
            result = env.step(action)
            if not lost and not env.is_success():
                lost.append(float(env.tcp_pose()[0][2]))
            return result

        stretched += max(past) > 0.5
        try:
            env.home(act=act, release=task.release_at_home)  # as trials retreat
        except HomeBlocked as e:  # a trial would end here, as an error
            blocked += 1
            print(f"seed {seed}: {e} (task done before it: {done}; fingers past range {past} cm)")
            continue
        succeeded += env.is_success()
        if done and not env.is_success():
            undone += 1
            print(
                f"seed {seed}: done before the retreat, undone by it (hand at z {lost[0]:.3f}) | "
                f"as it began: gripper state {state:.2f}, command {command:.2f}, hand at "
                f"{np.round(start, 3).tolist()}, fingers past their joint range by {past} cm",
                flush=True,
            )
    n = a.seeds[1] - a.seeds[0]
    print(f"{succeeded} of {n} done after the retreat, {undone} undone by it")
    print(f"{stretched} of {n} began it with a finger over 0.5 cm past its joint range")
    print(f"{blocked} of {n} held back on the rise (HomeBlocked: the trial would end in error)")
    env.close()


if __name__ == "__main__":
    main()
