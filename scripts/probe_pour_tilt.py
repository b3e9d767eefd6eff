"""Where a pour policy leaves the bottle after each primitive, seed by seed (diagnosis).

    .venv/bin/python scripts/probe_pour_tilt.py --store S --checkpoint pour-policy@v1 \
        [--seeds 900000 900025] [--vlm sim] [--no-travel-limit] [--median-gaps [PREFIX ...]] \
        [--hold STEPS] [--controller-tilts]

Evaluates the checkpoint on `pour` as the flywheel does (the VLM plans, checked against the demo
grammar; the side approaches end under the preset's confirming completion check; acquired gaps
on their axes within their training travel, those of the preset's `median_gaps` ending at their
median) and prints, after every primitive, how it ended; the bottle's tilt from upright; how far
the hand turned since the episode began; its turn during the primitive (a rotation vector in the
hand's frame, deg) against the rotation the policy asked for; how far the bottle turned in the
hand since the grasp closed (slip); the bottle's and the hand's position relative to the bowl;
the lowest point of the mouth's rim (x from the bowl's centre, height); where the beans are (in
the bowl as the success predicate counts them, still inside the bottle, elsewhere, and where
those lie); whether the sim's done check holds; then each episode's outcome
(sim ground truth). `--hold` holds the bottle still after the forward tilt (its line shows the
beans before the hold). `--controller-tilts` runs both tilts as a trial's controller would run
the true proposal (sim ground truth) from wherever the learned steps left the bottle, so a
failure can be put on the learned tilt or on the state before it.
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path
from types import SimpleNamespace

import mujoco
import numpy as np

from insight.acquisition.controller import execute_gap
from insight.acquisition.evaluate import evaluate
from insight.acquisition.plan_grammar import demo_grammar
from insight.acquisition.runtime import checkpoint_runner, completion_checks
from insight.acquisition.skill import load_skill
from insight.acquisition.trial import KnownOutcome
from insight.schemas import HOME_STEP, GapProposal
from insight.sim.tasks.predicates import bodies_in
from insight.sim.tasks.registry import load_task_spec, make_env
from insight.storage import open_store
from insight.vlm import load_vlm_preset, make_vlm


def _angle_deg(q1: np.ndarray, q2: np.ndarray) -> float:
    """The rotation angle between two unit quaternions (w, x, y, z)."""
    return math.degrees(2.0 * math.acos(min(1.0, abs(float(np.dot(q1, q2))))))


def _turn_in_hand(before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """How the hand turned from `before` to `after`, as a rotation vector (deg) in the hand's
    frame at `before`: a pitch about the gripper's local y reads (0, +-angle, 0)."""
    vec = np.zeros(3)
    mujoco.mju_quat2Vel(vec, _relative(before, after), 1.0)
    return np.degrees(vec)


def _relative(hand: np.ndarray, body: np.ndarray) -> np.ndarray:
    """`body`'s orientation in `hand`'s frame, as a quaternion."""
    out = np.zeros(4)
    conj = hand * np.array([1.0, -1.0, -1.0, -1.0])
    mujoco.mju_mulQuat(out, conj, body)
    return out


def _beans(env) -> tuple[int, int, int, np.ndarray]:
    """How many beans lie in the bowl (the pour's success test, per bean), inside the bottle
    (within its radius and height in its own frame), and elsewhere, and where the others lie
    relative to the bowl (their mean xy; nan when none)."""
    where = {k: v for k, v in env.task.success["fraction_in"].items() if k != "min_fraction"}
    in_bowl = bodies_in(env, **where)
    bowl = env.site_pos(where["site"])
    pos, quat = env.body_pose("bottle")
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, quat)
    rot = rot.reshape(3, 3)
    names = [env.model.body(i).name for i in range(env.model.nbody)]
    bottle_n, others = 0, []
    for name, inside in zip(
        (n for n in names if n.startswith(where["prefix"])), in_bowl, strict=True
    ):
        if inside:
            continue
        p = env.body_pose(name)[0]
        local = rot.T @ (p - pos)
        if np.linalg.norm(local[:2]) <= 0.034 and 0.0 <= local[2] <= 0.1:
            bottle_n += 1
        else:
            others.append(p[:2] - bowl[:2])
    mean = np.mean(others, axis=0) if others else np.full(2, np.nan)
    return sum(in_bowl), bottle_n, len(others), mean


def mouth_lip(env, radius: float = 0.03, height: float = 0.1) -> np.ndarray:
    """The lowest point of the bottle's mouth rim (world), where the beans leave a tilted bottle."""
    pos, quat = env.body_pose("bottle")
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, quat)
    phi = np.linspace(0.0, 2.0 * math.pi, 72, endpoint=False)
    rim = np.stack([radius * np.cos(phi), radius * np.sin(phi), np.full_like(phi, height)], 1)
    world = pos + rim @ rot.reshape(3, 3).T
    return world[int(np.argmin(world[:, 2]))]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", required=True)
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument(
        "--seeds", type=int, nargs=2, default=(900000, 900025), metavar=("FIRST", "END")
    )
    ap.add_argument("--vlm", default="sim")
    ap.add_argument(
        "--no-travel-limit",
        action="store_true",
        help="acquired gaps on their axis, as far as the policy goes (the lock before df10ba0)",
    )
    ap.add_argument(
        "--median-gaps",
        nargs="*",
        metavar="PREFIX",
        help="gaps ending at their median travel (default: the pour preset's; none: farthest)",
    )
    ap.add_argument(
        "--hold",
        type=int,
        default=0,
        metavar="STEPS",
        help="hold still this long after the forward tilt, the grip kept (as the gap controller "
        "settles 3 steps after each trial's motion)",
    )
    ap.add_argument(
        "--controller-tilts",
        action="store_true",
        help="both tilts as the controller runs the true proposal (sim ground truth)",
    )
    a = ap.parse_args()

    skill = load_skill("pour", median_gaps=a.median_gaps)
    runner = checkpoint_runner(a.store, a.checkpoint, skill, max_steps=120)
    if a.no_travel_limit:
        runner.envelopes = {label: e.unbounded() for label, e in runner.envelopes.items()}
    size = runner.policy.image_size or 64
    env = make_env("pour", width=size, height=size)
    vlm = make_vlm(load_vlm_preset(a.vlm), store=Path(tempfile.mkdtemp()), grounding=env)
    label = [""]
    start_hand: list[np.ndarray] = []  # the hand's orientation when the episode began
    grasped: list[np.ndarray] = []  # the bottle's orientation in the hand once it closed
    step_hand: list[np.ndarray] = []  # the hand's orientation when the primitive began

    def known(env_, step, obs, check):
        label[0] = step
        if not start_hand:
            start_hand.append(env.tcp_pose()[1])
        step_hand[:] = [env.tcp_pose()[1]]
        if a.controller_tilts and step.startswith("tilt bottle"):
            truth = env.gap_motion(step)
            proposal = GapProposal(
                axis=truth.axis, signed_magnitude_deg=math.degrees(truth.magnitude)
            )
            episode, gap, obs = execute_gap(env_, step, proposal, obs, limits=env.limits)
            ended = SimpleNamespace(ended_by="controller", steps=gap.steps)
            show(SimpleNamespace(outcome=ended, actions=np.asarray(episode.actions)))
            return KnownOutcome(ended_by="controller", steps=gap.steps), obs
        outcome, obs = runner(env_, step, obs, check)
        if step.startswith("tilt bottle forward") and a.hold:
            hold = np.zeros(7, np.float32)
            hold[6] = env.gripper_command
            for _ in range(a.hold):
                obs = env.step(hold).observation
        return outcome, obs

    def show(rollout) -> None:
        (x, y, z), bottle = env.body_pose("bottle")
        _, qx, qy, _ = bottle
        hand = env.tcp_pose()[1]
        in_hand = _relative(hand, bottle)
        if label[0] == "close gripper":
            grasped[:] = [in_hand]
        slip = _angle_deg(grasped[0], in_hand) if grasped else 0.0
        turned = _angle_deg(start_hand[0], hand)
        rx, ry, rz = _turn_in_hand(step_hand[0], hand)
        acts = np.asarray(rollout.actions, dtype=float).reshape(-1, 7)
        cx, cy, cz = np.degrees(acts[:, 3:6].sum(axis=0))
        (bx, by, _), _ = env.body_pose("bowl")
        up = max(-1.0, min(1.0, 1.0 - 2.0 * (qx * qx + qy * qy)))  # bottle axis . world z
        out = rollout.outcome
        in_bowl, in_bottle, other, where = _beans(env)
        tcp = env.tcp_pose()[0]
        lip = mouth_lip(env) - np.array([bx, by, 0.0])
        print(
            f"  {label[0][:30]:30s} {out.ended_by:16s} {out.steps:3d} steps | tilt "
            f"{math.degrees(math.acos(up)):6.1f} deg, hand {turned:6.1f} "
            f"(turn {rx:4.0f} {ry:4.0f} {rz:4.0f}, "
            f"asked {cx:4.0f} {cy:4.0f} {cz:4.0f}), "
            f"slip {slip:5.1f} | bottle - bowl "
            f"({100 * (x - bx):6.1f}, {100 * (y - by):5.1f}) cm, z {100 * z:5.1f} cm, hand "
            f"({100 * (tcp[0] - bx):6.1f}, {100 * (tcp[1] - by):5.1f}, {100 * tcp[2]:5.1f}) cm | "
            f"lip ({100 * lip[0]:5.1f}, {100 * lip[2]:4.1f}) cm | "
            f"beans {in_bowl:2d} bowl {in_bottle:2d} bottle {other:2d} else at "
            f"({100 * where[0]:5.1f}, {100 * where[1]:5.1f}) cm | done "
            f"{env.is_primitive_done(label[0])}",
            flush=True,
        )

    runner.on_rollout = show

    def episode_end(r) -> None:
        print(f"seed {r.seed}: {'ok' if r.truth_success else 'FAILED'}")
        start_hand.clear()
        grasped.clear()

    report = evaluate(
        env,
        vlm,
        known,
        task="pour",
        instruction=load_task_spec("pour").instruction,
        vocabulary=set(runner.policy.vocabulary) - {HOME_STEP},
        seeds=list(range(*a.seeds)),
        completion_check_for=completion_checks(vlm, skill.completion_check),
        plan_grammar=demo_grammar(open_store(a.store), a.checkpoint),
        on_episode=episode_end,
    )
    print(f"{report.successes}/{report.episodes}")


if __name__ == "__main__":
    main()
