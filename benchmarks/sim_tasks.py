"""Scripted success over many seeds: base demos (target >= 95%) and acquisition oracles (>= 90%).

.venv/bin/python benchmarks/sim_tasks.py [--seeds 50] [--tasks flip drawer_close]
    [--robot gripper|panda|xarm7] [--finger-limit-solref 0.002 1]
"""

from __future__ import annotations

import argparse
import time

from insight.sim import list_tasks, make_env
from insight.sim.scripted import run_scripted
from insight.sim.tasks.registry import SIM_ROBOTS

TARGET = {"base": 0.95, "acquisition": 0.90}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--tasks", nargs="*", default=None)
    ap.add_argument("--robot", default="gripper", choices=SIM_ROBOTS)
    ap.add_argument(
        "--finger-limit-solref",
        type=float,
        nargs=2,
        metavar=("TIMECONST", "DAMPRATIO"),
        help="stiffer finger joint limits than MuJoCo's default 0.02 1 (`SimEnv`)",
    )
    args = ap.parse_args()
    solref = tuple(args.finger_limit_solref) if args.finger_limit_solref else None
    print(f"robot: {args.robot}, finger limit solref: {solref or 'default'}")
    print(
        f"{'task':<24}{'kind':<13}{'scripted':<9}{'success':>12}{'target':>8}{'s/ep':>7}"
        "  failed seeds"
    )
    for name in args.tasks or list_tasks():
        env = make_env(name, cameras=(), robot=args.robot, finger_limit_solref=solref)
        t0 = time.perf_counter()
        failed = [s for s in range(args.seeds) if not run_scripted(env, s).success]
        dt = (time.perf_counter() - t0) / args.seeds
        ok = args.seeds - len(failed)
        kind = env.task.kind
        mark = "ok" if ok / args.seeds >= TARGET[kind] else "LOW"
        who = "oracle" if kind == "acquisition" else "demo"
        print(
            f"{name:<24}{kind:<13}{who:<9}{ok:>5}/{args.seeds:<3}{ok / args.seeds:>4.0%}"
            f"{TARGET[kind]:>7.0%} {mark:<3}{dt:>5.2f}  {failed[:10]}",
            flush=True,
        )
        env.close()


if __name__ == "__main__":
    main()
