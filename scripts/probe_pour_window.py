"""How far from the side of the bowl, and at what tilt, the pour's oracle solution still pours.

    .venv/bin/python scripts/probe_pour_window.py [--offsets -0.10 -0.115 -0.13] \
        [--tilts 120 143] [--seeds 900000 900006] [--side-grip 0.55]

Runs `pour`'s scripted oracle solution (the known steps from their scripts, each gap one
single-axis motion) with the carry to "the side of the bowl" ending at another x offset from
the bowl (the task's is -0.115 m) and the forward tilt at another angle, and prints per pair
the episodes that succeeded, the beans each left in the bowl (sim ground truth) and how far from
the bowl's centre the lowest point of the mouth's rim ended the forward tilt. A learned approach
ends 0.5-1 cm from the scripted one; this shows which tilts tolerate that. `--side-grip` grasps
the bottle at another fraction of its height (`insight/sim/objects.py: SIDE_GRIP`).
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

import numpy as np
import yaml
from probe_pour_tilt import mouth_lip  # scripts/ is on the path of a script run

from insight.sim.scripted import run_oracle
from insight.sim.tasks.predicates import bodies_in
from insight.sim.tasks.registry import make_env, task_path


def _variant(offset: float, tilt_deg: float, side_grip: float | None = None) -> dict:
    spec = yaml.safe_load(task_path("pour").read_text())
    if side_grip is not None:
        spec["objects"]["bottle"]["params"]["side_grip"] = side_grip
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
    ap.add_argument("--side-grip", type=float, help="fraction of the bottle's height")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for offset in a.offsets:
            for tilt in a.tilts:
                path = Path(tmp) / "pour.yaml"  # the file name is the task's name
                spec = _variant(offset, tilt, a.side_grip)
                path.write_text(yaml.safe_dump(spec, sort_keys=False))
                env = make_env(path, width=32, height=32)
                ok, beans, lips = 0, [], []
                for seed in range(*a.seeds):
                    lip: list[float] = []

                    def at_tilt_end(obs, action, lip=lip, env=env) -> None:
                        # the oracle's tilts are its only pure dry motions: the forward one's end
                        pure_dry = action[4] != 0 and not np.any(action[[0, 1, 2, 3, 5]])
                        if pure_dry and not lip:
                            lip[:] = [math.nan]
                        elif not pure_dry and lip and math.isnan(lip[0]):
                            lip[:] = [float(mouth_lip(env)[0] - env.site_pos("bowl")[0])]

                    ok += run_oracle(env, seed, on_step=at_tilt_end).success
                    beans.append(_beans_in_bowl(env))
                    lips.append(100 * lip[0] if lip else math.nan)
                env.close()
                print(
                    f"side of the bowl at x {100 * offset:+5.1f} cm, tilt {tilt:5.1f} deg: "
                    f"{ok}/{len(beans)} poured; beans in the bowl {beans}; lip at x "
                    f"{min(lips):+.1f}..{max(lips):+.1f} cm",
                    flush=True,
                )


if __name__ == "__main__":
    main()
