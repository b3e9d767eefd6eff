"""How far from the side of the bowl, and at what tilt, the pour's oracle solution still pours.

    .venv/bin/python scripts/probe_pour_window.py [--offsets -0.10 -0.115 -0.13] \
        [--tilts 120 143] [--seeds 900000 900006]

Runs `pour`'s scripted oracle solution (the known steps from their scripts, each gap one
single-axis motion) with the carry to "the side of the bowl" ending at another x offset from
the bowl (the task's is -0.115 m) and the forward tilt at another angle, and prints per pair
the episodes that succeeded and the beans each left in the bowl (sim ground truth). A learned
approach ends 0.5-1 cm from the scripted one; this shows which tilts tolerate that.
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

import yaml

from insight.sim.scripted import run_oracle
from insight.sim.tasks.predicates import bodies_in
from insight.sim.tasks.registry import make_env, task_path


def _variant(offset: float, tilt_deg: float) -> dict:
    spec = yaml.safe_load(task_path("pour").read_text())
    for step in spec["plan"]:
        if step["label"] == "move gripper to the side of the bowl":
            step["script"]["move_to"]["offset"][0] = offset
            step["done"]["near_xy"]["offset"][0] = offset
        if step["label"] == "tilt bottle forward to pour":
            step["gap"]["tilt_toward"]["angle"] = math.radians(tilt_deg)
    return spec


def _beans_in_bowl(env) -> int:
    """Beans the pour's success test counts as in the bowl."""
    where = {k: v for k, v in env.task.success["fraction_in"].items() if k != "min_fraction"}
    return sum(bodies_in(env, **where))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--offsets", type=float, nargs="+", default=[-0.10, -0.115, -0.13])
    ap.add_argument("--tilts", type=float, nargs="+", default=[120.0, 143.0], help="deg")
    ap.add_argument(
        "--seeds", type=int, nargs=2, default=(900000, 900006), metavar=("FIRST", "END")
    )
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for offset in a.offsets:
            for tilt in a.tilts:
                path = Path(tmp) / "pour.yaml"  # the file name is the task's name
                path.write_text(yaml.safe_dump(_variant(offset, tilt), sort_keys=False))
                env = make_env(path, width=32, height=32)
                ok, beans = 0, []
                for seed in range(*a.seeds):
                    ok += run_oracle(env, seed).success
                    beans.append(_beans_in_bowl(env))
                env.close()
                print(
                    f"side of the bowl at x {100 * offset:+5.1f} cm, tilt {tilt:5.1f} deg: "
                    f"{ok}/{len(beans)} poured; beans in the bowl {beans}",
                    flush=True,
                )


if __name__ == "__main__":
    main()
