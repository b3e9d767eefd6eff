"""Where a policy's primitives leave the hand on a task's scene, seed by seed (diagnosis).

    .venv/bin/python scripts/probe_primitives.py --store S --checkpoint C --task pour \
        --site bottle_side --labels "move gripper to the side of the bottle" --seeds 0 5 \
        [--robot sim|sim-panda] [--trial sim_exact]

From `reset(seed)` and home, runs each label on the policy (learned termination, no completion
check; 120 steps at most) and prints how each ended, whether the sim's done check holds, and the
tcp minus the site. With `--trial PRESET` it then runs a whole trial from the same seed with that
VLM preset (gaps on the single-axis controller) and prints whether the task succeeded. A task
variant (another scene) is a task YAML in a `--config-dir`-style directory on INSIGHT_CONFIG_PATH.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

from insight.acquisition.runtime import PolicyRunner
from insight.acquisition.trial import run_trial
from insight.policy.runner import load_policy
from insight.policy.training import resolve_checkpoint
from insight.robots.config import sim_robot
from insight.schemas import HOME_STEP
from insight.sim.tasks.registry import load_task_spec, make_env
from insight.storage import open_store
from insight.vlm import load_vlm_preset, make_vlm


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", required=True)
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument("--task", required=True)
    ap.add_argument("--site", required=True, help="sim site the tcp is measured against")
    ap.add_argument("--labels", required=True, help="primitive labels to run, '|'-separated")
    ap.add_argument("--seeds", type=int, nargs=2, default=(0, 5), metavar=("FIRST", "END"))
    ap.add_argument("--robot", default="sim")
    ap.add_argument("--trial", default=None, metavar="VLM_PRESET")
    a = ap.parse_args()

    st = open_store(a.store)
    policy = load_policy(resolve_checkpoint(st, a.checkpoint).parent)
    size = policy.image_size or 64
    env = make_env(a.task, width=size, height=size, robot=sim_robot(a.robot))
    known = PolicyRunner(policy, max_steps=120)
    spec = load_task_spec(a.task)
    vlm = None
    if a.trial:
        ledger = Path(tempfile.mkdtemp(prefix="insight-probe-"))
        vlm = make_vlm(load_vlm_preset(a.trial), store=ledger, grounding=env)
    for seed in range(*a.seeds):
        env.reset(seed)
        obs = env.home()
        ends = []
        for label in a.labels.split("|"):
            out, obs = known(env, label, obs, None)
            done = "done" if env.is_primitive_done(label) else "not done"
            ends.append(f"{label}: {out.ended_by} after {out.steps}, {done}")
        rel = env.tcp_pose()[0] - env.site_pos(a.site)
        line = f"seed {seed}: tcp - {a.site} {np.round(rel, 3).tolist()} | " + " | ".join(ends)
        if vlm is not None:
            r = run_trial(
                env,
                vlm,
                known,
                instruction=spec.instruction,
                vocabulary=set(policy.vocabulary) - {HOME_STEP},
                seed=seed,
                judge=False,
            ).result
            line += f" | trial ({a.trial}): {'success' if r.truth_success else 'failure'}"
        print(line, flush=True)
    env.close()


if __name__ == "__main__":
    main()
