"""What a twist does to the bottle, seed by seed (diagnosis of twist failures).

    .venv/bin/python scripts/probe_twist.py --store S --checkpoint twist-policy@v1 \
        --seeds 900000 900012
    .venv/bin/python scripts/probe_twist.py --scripted --creep 0.00015 --seeds 0 6

Learned (default): from `reset(seed)` and home, the policy runs "move gripper above the bottle cap",
"close gripper" and "twist open the cap" (learned termination, no VLM); scripted: the task's oracle
rollout, its twist's commands raised `--creep` m a step (a hand that creeps up while it twists).
Prints whether the cap unlocked, (learned) how far above the cap's grasp point and how far off
it in xy the approach ended, how the close ended and the bottle's tilt after it, the thread's,
hand's and bottle's turn (deg), the table's smallest normal force on the bottle during the twist
and the steps a finger touched the bottle itself. `--axis-locked` runs
the twist on its axis as a skill does (`axis_locked`); `--task twist_then_pour` runs the same
three primitives on that task's scenes (its bottles stand in a smaller corner of the table), and
with `--carry` goes on as its plan does (lift the cap, carry it to the side of the bowl, drop it,
home, approach the bottle's side) and prints where the carry ended, where the cap lies and
whether the side approach reached the bottle. A task variant (another bottle mass, say) is a task
YAML on INSIGHT_CONFIG_PATH.
"""

from __future__ import annotations

import argparse
import math

import mujoco
import numpy as np

from insight import rotations
from insight.sim.scripted import run_oracle
from insight.sim.tasks.registry import make_env

TWIST = "twist open the cap"


class TwistWatch:
    """Wraps `env.step`: while the hand turns about its z axis, records the bottle's table force
    and finger contacts, and (scripted) adds `creep` m of rise to each command."""

    def __init__(self, env, creep: float = 0.0, always: bool = False):
        self.env, self.creep, self.always = env, creep, always
        m = env.model
        self.table, self.base = m.geom("table").id, m.geom("bottle_base").id
        self.fingers = {m.geom(n).id for n in ("finger_l_geom", "finger_r_geom")}
        self.bottle = {
            i
            for i in range(m.ngeom)
            if (m.geom(i).name or "").startswith("bottle_")
            and not (m.geom(i).name or "").startswith("bottle_cap")
        }
        self.table_n: list[float] = []
        self.touches = 0
        self._step = env.step
        env.step = self.step

    def step(self, action):
        a = np.array(action, dtype=np.float32)
        twisting = self.always or abs(float(a[5])) > 1e-6
        if twisting:
            a[2] += self.creep
        out = self._step(a)
        if twisting:
            m, d, f = self.env.model, self.env.data, np.zeros(6)
            n, touch = 0.0, False
            for i in range(d.ncon):
                c = d.contact[i]
                pair = {c.geom1, c.geom2}
                if pair == {self.table, self.base}:
                    mujoco.mj_contactForce(m, d, i, f)
                    n += f[0]
                touch |= bool(pair & self.fingers) and bool(pair & self.bottle)
            self.table_n.append(n)
            self.touches += touch
        return out

    def close(self) -> None:
        self.env.step = self._step


def _yaw(quat) -> float:
    return float(rotations.euler_xyz(quat)[2])


def _tilt(env, body: str = "bottle") -> float:
    """Degrees between a body's axis and world up."""
    up = rotations.quat_to_mat(env.body_pose(body)[1])[2, 2]
    return math.degrees(math.acos(float(np.clip(up, -1.0, 1.0))))


def _carry(env, runner, obs) -> str:
    """twist_then_pour after the twist: the cap carried to the side of the bowl and dropped, home,
    then the side approach to the bottle; where each ended."""
    for label in ("lift upward", "move gripper to the side of the bowl"):
        _, obs = runner(env, label, obs, None)
    beside = env.site_pos("bowl")[:2] + np.array([-0.115, 0.0])
    carried = 100 * np.linalg.norm(env.tcp_pose()[0][:2] - beside)
    _, obs = runner(env, "open gripper", obs, None)
    obs = env.home()
    cap = 100 * np.linalg.norm(env.body_pose("bottle_cap")[0][:2] - env.body_pose("bottle")[0][:2])
    side, obs = runner(env, "move gripper to the side of the bottle", obs, None)
    reached = env.is_primitive_done("move gripper to the side of the bottle")
    return (
        f" | carry ended {carried:4.1f} cm from beside the bowl, cap {cap:5.1f} cm from the "
        f"bottle, side approach {side.ended_by}/{side.steps} {'reached' if reached else 'MISSED'}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store")
    ap.add_argument("--checkpoint")
    ap.add_argument("--task", default="twist", help="a task whose plan starts with the twist's")
    ap.add_argument("--scripted", action="store_true")
    ap.add_argument("--creep", type=float, default=0.0, help="m of rise per twist step (scripted)")
    ap.add_argument(
        "--axis-locked",
        action="store_true",
        help="acquired gaps on their axis, as the task's skill preset runs them",
    )
    ap.add_argument(
        "--carry",
        action="store_true",
        help="twist_then_pour: also carry the cap away, home and approach the bottle's side",
    )
    ap.add_argument(
        "--seeds", type=int, nargs=2, default=(900000, 900012), metavar=("FIRST", "END")
    )
    a = ap.parse_args()
    if not a.scripted and not (a.store and a.checkpoint):
        ap.error("--store and --checkpoint are needed unless --scripted")
    if a.carry and (a.scripted or a.task != "twist_then_pour"):
        ap.error("--carry is for the learned policy on --task twist_then_pour")

    if a.scripted:
        env, runner = make_env(a.task, cameras=()), None
    else:
        from insight.acquisition.runtime import checkpoint_runner
        from insight.acquisition.skill import load_skill

        skill = load_skill(a.task, axis_locked=a.axis_locked)
        runner = checkpoint_runner(a.store, a.checkpoint, skill)
        size = runner.policy.image_size or 64
        env = make_env(a.task, width=size, height=size)
    thread = env.model.joint("bottle_thread").qposadr[0]
    unlocked = 0
    for seed in range(*a.seeds):
        grasp = ""  # learned: the tcp's height above the cap's grasp point after the approach
        if runner is None:
            yaws: list[tuple[float, float]] = []
            watch = TwistWatch(env, a.creep)
            run_oracle(
                env,
                seed,
                on_step=lambda o, act, y=yaws: y.append(
                    (_yaw(env.tcp_pose()[1]), _yaw(env.body_pose("bottle")[1]))
                ),
            )
            (h0, b0), (h1, b1) = yaws[0], yaws[-1]
        else:
            env.reset(seed)
            obs = env.home()
            _, obs = runner(env, "move gripper above the bottle cap", obs, None)
            off = 1000 * (env.tcp_pose()[0] - env.site_pos("bottle_cap_grip"))
            close, obs = runner(env, "close gripper", obs, None)
            grasp = (
                f"grasp {off[2]:+5.1f} mm, {np.linalg.norm(off[:2]):4.1f} mm off in xy; close "
                f"{close.ended_by}/{close.steps}, bottle tilt {_tilt(env):4.1f} deg | "
            )
            h0, b0 = _yaw(env.tcp_pose()[1]), _yaw(env.body_pose("bottle")[1])
            watch = TwistWatch(env, always=True)
            _, obs = runner(env, TWIST, obs, None)
            h1, b1 = _yaw(env.tcp_pose()[1]), _yaw(env.body_pose("bottle")[1])
        watch.close()
        done = env.is_primitive_done(TWIST)
        unlocked += done
        carry = _carry(env, runner, obs) if a.carry else ""

        def turn(x0: float, x1: float) -> float:
            return math.degrees(rotations.wrap_angle(x1 - x0))

        print(
            f"seed {seed}: {'unlocked' if done else 'locked  '} {grasp}"
            f"thread {math.degrees(float(env.data.qpos[thread])):6.1f} "
            f"hand {turn(h0, h1):7.1f} bottle {turn(b0, b1):6.1f} deg | "
            f"table force min {min(watch.table_n, default=float('nan')):5.2f} N | "
            f"finger on bottle {watch.touches}/{len(watch.table_n)} steps{carry}",
            flush=True,
        )
    print(f"unlocked {unlocked}/{a.seeds[1] - a.seeds[0]}")
    env.close()


if __name__ == "__main__":
    main()
