"""Where a pour policy leaves the bottle after each primitive, seed by seed (diagnosis).

    .venv/bin/python scripts/probe_pour_tilt.py --store S --checkpoint pour-policy@v1 \
        [--seeds 900000 900025] [--vlm sim]

Evaluates the checkpoint on `pour` as the flywheel does (the VLM plans, checked against the demo
grammar; the side approaches end under the preset's confirming completion check) and prints,
after every primitive, how it ended, the bottle's tilt from upright, its position relative to the
bowl and whether the sim's done check holds; then each episode's outcome (sim ground truth).
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

from insight.acquisition.evaluate import evaluate
from insight.acquisition.plan_grammar import demo_grammar
from insight.acquisition.runtime import PolicyRunner, completion_checks
from insight.acquisition.skill import load_skill
from insight.policy.runner import load_policy
from insight.policy.training import resolve_checkpoint
from insight.schemas import HOME_STEP
from insight.sim.tasks.registry import load_task_spec, make_env
from insight.storage import open_store
from insight.vlm import load_vlm_preset, make_vlm


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", required=True)
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument(
        "--seeds", type=int, nargs=2, default=(900000, 900025), metavar=("FIRST", "END")
    )
    ap.add_argument("--vlm", default="sim")
    a = ap.parse_args()

    store = open_store(a.store)
    policy = load_policy(resolve_checkpoint(store, a.checkpoint).parent)
    size = policy.image_size or 64
    env = make_env("pour", width=size, height=size)
    vlm = make_vlm(load_vlm_preset(a.vlm), store=Path(tempfile.mkdtemp()), grounding=env)
    label = [""]

    class Runner(PolicyRunner):
        def __call__(self, env_, step, obs, check):
            label[0] = step
            return super().__call__(env_, step, obs, check)

    def show(rollout) -> None:
        (x, y, z), (_, qx, qy, _) = env.body_pose("bottle")
        (bx, by, _), _ = env.body_pose("bowl")
        up = max(-1.0, min(1.0, 1.0 - 2.0 * (qx * qx + qy * qy)))  # bottle axis . world z
        out = rollout.outcome
        print(
            f"  {label[0][:30]:30s} {out.ended_by:16s} {out.steps:3d} steps | tilt "
            f"{math.degrees(math.acos(up)):6.1f} deg | bottle - bowl "
            f"({100 * (x - bx):6.1f}, {100 * (y - by):5.1f}) cm, z {100 * z:5.1f} cm | done "
            f"{env.is_primitive_done(label[0])}",
            flush=True,
        )

    report = evaluate(
        env,
        vlm,
        Runner(policy, max_steps=120, on_rollout=show),
        task="pour",
        instruction=load_task_spec("pour").instruction,
        vocabulary=set(policy.vocabulary) - {HOME_STEP},
        seeds=list(range(*a.seeds)),
        completion_check_for=completion_checks(vlm, load_skill("pour").completion_check),
        plan_grammar=demo_grammar(store, a.checkpoint),
        on_episode=lambda r: print(f"seed {r.seed}: {'ok' if r.truth_success else 'FAILED'}"),
    )
    print(f"{report.successes}/{report.episodes}")


if __name__ == "__main__":
    main()
