"""One checkpoint evaluated on a task under three ways of ending its checked primitives (diagnosis).

    .venv/bin/python scripts/completion_check_eval.py --store S --checkpoint pour-policy@v1 \
        --task pour --labels "move gripper to the side of" --mode none|early|confirm \
        [--episodes 25] [--vlm sim] [--consecutive 2 --check-every 5 --warmup 10] [--failures]

`none`: learned termination only; `early`: the paper's VLM completion check may end the labelled
primitives early; `confirm`: also, learned progress ends them only if the VLM agrees
(`confirms_progress`). Seeds from 900000 (the skills' held-out evaluation seeds); prints the
task's score (sim ground truth) and the oracle's.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from insight.acquisition.evaluate import evaluate
from insight.acquisition.runtime import PolicyRunner, completion_checks
from insight.acquisition.skill import CompletionCheckConfig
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
    ap.add_argument("--task", required=True)
    ap.add_argument("--labels", required=True, help="label prefixes, '|'-separated")
    ap.add_argument("--mode", choices=("none", "early", "confirm"), required=True)
    ap.add_argument("--episodes", type=int, default=25)
    ap.add_argument("--vlm", default="sim")
    ap.add_argument("--consecutive", type=int, default=2)
    ap.add_argument("--check-every", type=int, default=5)
    ap.add_argument("--warmup", type=int, default=10)
    ap.add_argument("--failures", action="store_true", help="print each failed episode's steps")
    a = ap.parse_args()

    policy = load_policy(resolve_checkpoint(open_store(a.store), a.checkpoint).parent)
    env = make_env(a.task, width=policy.image_size or 64, height=policy.image_size or 64)
    vlm = make_vlm(load_vlm_preset(a.vlm), store=Path(tempfile.mkdtemp()), grounding=env)
    cfg = CompletionCheckConfig(
        labels=a.labels.split("|"),
        confirms_progress=a.mode == "confirm",
        consecutive=a.consecutive,
        check_every=a.check_every,
        warmup_steps=a.warmup,
    )
    report = evaluate(
        env,
        vlm,
        PolicyRunner(policy, max_steps=120),
        task=a.task,
        instruction=load_task_spec(a.task).instruction,
        vocabulary=set(policy.vocabulary) - {HOME_STEP},
        seeds=list(range(900_000, 900_000 + a.episodes)),
        completion_check_for=completion_checks(vlm, cfg) if a.mode != "none" else lambda _: None,
        on_episode=_show_failure if a.failures else None,
    )
    print(
        f"{a.mode}: {report.successes}/{report.episodes} (oracle {report.oracle_successes}; "
        f"{report.undone_by_home} undone by the retreat home)"
    )


def _show_failure(r) -> None:
    if r.truth_success:
        return
    steps = ", ".join(
        f"{p.label} [{p.ended_by} {p.steps}, done {p.truth_done}]" for p in r.primitives
    )
    print(f"seed {r.seed} failed: {r.error or steps} (before home: {r.truth_before_home})")


if __name__ == "__main__":
    main()
