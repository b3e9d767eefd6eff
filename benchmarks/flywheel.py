"""Flywheel benchmark: base demos -> policy -> acquire the skill's gaps -> retrain -> evaluate.

    python benchmarks/flywheel.py --skill flip [--demos 50] [--train-steps 8000] [--max-trials 250]
                                  [--target 120] [--retrain-steps 3000] [--eval 25] [--retention 10]
                                  [--base NAME@vN --checkpoint NAME@vN]
                                  [--vlm sim|sim_exact|sim_doubled] [--no-oracle] [--failure-aware]
                                  [--no-axis-locked]
                                  [--eval-seeds FIRST] [--curve 25,50,100,150,250]
                                  [--train-seeds 0,1,2] [--retrain-lr LR]

Prints, next to the paper's figures: the VLM preset, trials, acquired primitives, acquisition
yield, the oracle's precision and recall against sim truth, end-to-end success over held-out seeds
(>= 25 by default from FIRST = 900000, disjoint from demo and trial seeds) and retention on the
base skill. `--no-oracle` is the ablation that accepts every trial that ran without error. Runs the
same `demo` flow as `insight demo`, with the sizes given here; with `--base` and `--checkpoint` (a
segmented base dataset and a policy trained on it, e.g. from benchmarks/policy_pickplace.py) it
skips recording, ingest, segmentation and base training and runs the `flywheel` flow from them.
`--curve N1,N2,...` runs the flywheel once per accepted count from the same base (trials already run
come back from the cache, so each count's data is the first N accepted of one sequence of trials),
retrains from the base at each and evaluates: the report's success_curve.png then plots success
against total trials with the acquired count at each point, the base policy at 0 and the paper's
figures. `--train-seeds S1,S2,...` retrains once per training seed from the same trials (they come
back from the cache) and evaluates each, then prints every seed's figures with their mean and
range: how much of one run's end-to-end figure is the training draw. A skill that acquires
nothing (twist_then_pour) trains nothing; give it one checkpoint per seed instead
(`--checkpoint pour-policy@v1,pour-policy@v2,...`, e.g. the pour runs of `--train-seeds`).
"""

from __future__ import annotations

import argparse
import os
import time
from functools import partial

from insight.acquisition.report import pct, spread
from insight.acquisition.skill import load_skill
from insight.cli.demo import PAPER, show_summary
from insight.flows import demo as demo_flows
from insight.flows.flywheel import flywheel
from insight.storage import open_store


def _counts(text: str) -> list[int]:
    counts = [int(x) for x in text.split(",") if x.strip()]
    if not counts or any(c <= 0 for c in counts) or counts != sorted(set(counts)):
        raise argparse.ArgumentTypeError(
            f"expected increasing positive counts like 25,50,100, got {text!r}"
        )
    return counts


def _seeds(text: str) -> list[int]:
    try:
        seeds = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        seeds = []
    if not seeds or len(set(seeds)) != len(seeds) or any(x < 0 for x in seeds):
        raise argparse.ArgumentTypeError(
            f"expected distinct non-negative training seeds like 0,1,2, got {text!r}"
        )
    return seeds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skill", default="flip")
    ap.add_argument("--demos", type=int, default=50)
    ap.add_argument("--train-steps", type=int, default=8000)
    ap.add_argument("--max-trials", type=int, default=250)
    ap.add_argument("--target", type=int, default=120, help="accepted trials to stop at")
    ap.add_argument("--retrain-steps", type=int, default=3000)
    ap.add_argument(
        "--retrain-lr",
        type=float,
        default=None,
        help="peak learning rate of the retrain (default: the skill's, else the policy's own)",
    )
    ap.add_argument("--eval", type=int, default=25)
    ap.add_argument("--retention", type=int, default=10)
    ap.add_argument("--store", default=os.environ.get("INSIGHT_HOME"))
    ap.add_argument("--base", help="segmented base dataset NAME@vN (with --checkpoint)")
    ap.add_argument("--checkpoint", help="base policy NAME@vN trained on --base")
    ap.add_argument(
        "--vlm",
        default=None,
        help="configs/vlm preset (default: the skill's, i.e. the fallible sim)",
    )
    ap.add_argument(
        "--no-oracle", action="store_true", help="ablation: accept every trial without error"
    )
    ap.add_argument(
        "--failure-aware",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="rejected attempts feed the next proposal (default: the skill preset's)",
    )
    ap.add_argument(
        "--keeps-checked",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="train on accepted trials' checked known runs too (default: the skill preset's)",
    )
    ap.add_argument(
        "--axis-locked",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="run acquired gaps on their axis only (default: the skill preset's, on)",
    )
    ap.add_argument("--eval-seeds", type=int, default=None, help="first held-out evaluation seed")
    ap.add_argument(
        "--curve",
        type=_counts,
        default=None,
        metavar="N1,N2,...",
        help="accepted counts to retrain and evaluate at (a success curve; needs --base)",
    )
    ap.add_argument(
        "--train-seeds",
        type=_seeds,
        default=None,
        metavar="S1,S2,...",
        help="retrain and evaluate once per training seed from the same trials (needs --base)",
    )
    a = ap.parse_args()
    if (a.curve or a.train_seeds) and not a.base:
        ap.error("--curve and --train-seeds need --base and --checkpoint")
    if a.curve and a.train_seeds:
        ap.error("--curve and --train-seeds are separate runs")
    if bool(a.base) != bool(a.checkpoint):
        ap.error("--base and --checkpoint go together")
    checkpoints = a.checkpoint.split(",") if a.checkpoint else []
    acquires = load_skill(a.skill).acquire
    if len(checkpoints) > 1 and (acquires or a.curve or a.train_seeds):
        ap.error(
            "several --checkpoint values are for a skill that acquires and trains nothing "
            "(each is evaluated); use --train-seeds to retrain one at several seeds"
        )
    if a.train_seeds and not acquires:
        ap.error(
            f"{a.skill} acquires and trains nothing: give one --checkpoint per training seed "
            "(A,B,C) instead of --train-seeds"
        )
    variant = dict(
        vlm=a.vlm,
        oracle=False if a.no_oracle else None,
        failure_aware=a.failure_aware,
        eval_seed_offset=a.eval_seeds,
        keeps_checked=a.keeps_checked,
        axis_locked=a.axis_locked,
        retrain_lr=a.retrain_lr,
    )
    if not a.base and any(v is not None for v in variant.values()):
        ap.error(
            "--vlm, --no-oracle, --failure-aware, --keeps-checked, --axis-locked, --eval-seeds "
            "and --retrain-lr need --base and --checkpoint"
        )
    size = demo_flows.DemoSize(
        demos=a.demos,
        train_steps=a.train_steps,
        max_trials=a.max_trials,
        target_successes=a.target,
        retrain_steps=a.retrain_steps,
        eval_episodes=a.eval,
        retention_episodes=a.retention,
    )
    st = open_store(a.store)
    t0 = time.perf_counter()
    fly = partial(
        flywheel,
        a.skill,
        base=a.base,
        max_trials=a.max_trials,
        retrain_steps=a.retrain_steps,
        eval_episodes=a.eval,
        retention_episodes=a.retention,
        store=str(st.root),
        **variant,
    )
    runs = []  # (what differs, summary) with --train-seeds or several checkpoints
    if a.base and (a.train_seeds or len(checkpoints) > 1):
        draws = (
            [
                (f"training seed {s}", dict(checkpoint=checkpoints[0], train_seed=s))
                for s in a.train_seeds
            ]
            if a.train_seeds
            else [(f"checkpoint {c}", dict(checkpoint=c)) for c in checkpoints]
        )
        for name, draw in draws:
            summary = fly(target_successes=a.target, **draw)
            runs.append((name, summary))
            print("\n".join(["runs so far:", *spread(runs)]), flush=True)
    elif a.base:
        for target in a.curve or [a.target]:
            summary = fly(checkpoint=a.checkpoint, target_successes=target)
            if a.curve:
                p = summary.curve[-1]
                print(
                    f"curve point: target {target}: {p.acquired_episodes} acquired in "
                    f"{p.trials} trials, "
                    f"end-to-end {100 * p.success_rate:.0f}%, retention "
                    + ", ".join(f"{r.task} {r.successes}/{r.episodes}" for r in summary.retention),
                    flush=True,
                )
            if summary.accepted < target:
                break  # the trial budget ran out: a bigger target would rerun the same data
    else:
        summary = demo_flows.demo(
            skill=a.skill, from_scratch=True, size=size.model_dump(), store=str(st.root)
        )
    wall = time.perf_counter() - t0
    show_summary(summary, st.root)
    e, o = summary.evaluation, summary.oracle
    pr = (
        f"oracle precision {pct(o.precision)} recall {pct(o.recall)} "
        f"({o.true_successes}/{o.judged} trials truly succeeded)"
        if o
        else "oracle -"
    )
    print(
        f"\n{a.skill} [vlm {summary.vlm}{'' if summary.oracle_used else ', no oracle'}"
        f"{', failure-aware' if summary.failure_aware else ''}"
        f"{f', {summary.gap_lock_text}' if summary.gap_lock_text else ''}]: "
        f"trials {summary.trials}, accepted {summary.accepted} "
        f"(yield {100 * summary.yield_rate:.0f}%), {pr}, acquired episodes "
        f"{summary.acquired_episodes} (+{summary.kept_known_episodes} kept known"
        f"{f', {summary.unchecked_gap_episodes} gaps left out' if summary.checks_gaps else ''}), "
        f"end-to-end {e.successes}/{e.episodes} "
        f"({100 * e.success_rate:.0f}%, {e.interval_text()}, "
        f"seeds {e.seeds[0]}-{e.seeds[-1]}, judged by {e.judged_by}; "
        f"oracle said {e.oracle_successes}; "
        f"{e.undone_by_home} failed only on the retreat home), retention "
        + ", ".join(f"{r.task} {r.successes}/{r.episodes}" for r in summary.retention)
        + f", wall {wall / 60:.1f} min"
    )
    if runs:
        print(f"\n{a.skill}: {len(runs)} runs (the last one's report above)")
        print("\n".join(spread(runs)))
    print(f"paper: {PAPER.get(a.skill, '-')}")


if __name__ == "__main__":
    main()
