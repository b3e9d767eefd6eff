"""Train cpu-small on segmented pick-and-place demos, then run the plan on 50 held-out seeds.

    python benchmarks/policy_pickplace.py pp-seg@v1 [--steps N] [--seeds 50] [--first-seed 0]

The dataset is the output of `insight sim record --task pick_place --seed 1000 ...` +
`insight ingest` + `insight segment`; evaluation seeds (default 0..49) must not be among the
demo seeds: the seeds recorded in the source MCAP files (found through the dataset's lineage) are
read, an overlap is an error, and a dataset whose sources cannot be read is reported unverified.
Prints training time, per-primitive success (the sim's privileged done check after each
primitive) and end-to-end task success.
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict
from pathlib import Path

from insight.acquisition.runtime import PolicyRunner
from insight.acquisition.task_plan import run_task_plan
from insight.ingest.sources import episode_sources
from insight.policy.runner import load_policy
from insight.policy.training import train
from insight.storage import Store, open_store


def demo_seeds(store: Store, dataset: str) -> list[int] | None:
    """Seeds of the demos behind `dataset` (from its ingest ancestor's MCAP metadata), or None."""
    from insight.ingest.mcapio import read_mcap
    from insight.robots.recorder import METADATA_NAME

    rec = store.lineage(dataset)
    while rec.stage != "ingest":
        if not rec.parents:
            return None
        rec = store.lineage(str(rec.parents[0]))
    seeds = []
    for ep in episode_sources(store, rec.ref):
        try:
            seeds.append(int(read_mcap(Path(ep["source"]), set()).metadata[METADATA_NAME]["seed"]))
        except (KeyError, ValueError):  # an unreadable file raises IngestError, a ValueError
            return None
    return seeds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset", help="segmented pick-and-place dataset NAME@vN")
    ap.add_argument("--steps", type=int, default=None)
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--max-steps", type=int, default=150, help="step limit per primitive")
    ap.add_argument(
        "--checkpoint", default=None, help="skip training, evaluate this checkpoint dir"
    )
    ap.add_argument("--n-action-steps", type=int, default=None, help="override the checkpoint's")
    args = ap.parse_args()

    store = open_store()
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    known = demo_seeds(store, args.dataset)
    if known is None:
        print(f"demo seeds of {args.dataset}: unverified (sources unreadable)")
    else:
        if overlap := sorted(set(known) & set(seeds)):
            raise SystemExit(f"evaluation seeds {overlap[:5]}... are demo seeds of {args.dataset}")
        print(
            f"demo seeds of {args.dataset}: {len(known)} demos, {len(set(known))} distinct, "
            f"none among the evaluation seeds"
        )
    if args.checkpoint:
        ckpt, train_s = args.checkpoint, float("nan")
    else:
        t0 = time.perf_counter()
        ckpt = train(
            args.dataset,
            "cpu-small",
            steps=args.steps,
            store=store,
            out="bench-pickplace",
            on_step=lambda s, loss: (
                print(f"step {s} loss {loss:.4f}", flush=True) if s % 200 == 0 else None
            ),
        )
        train_s = time.perf_counter() - t0
    policy = load_policy(ckpt, n_action_steps=args.n_action_steps)
    known_runner = PolicyRunner(policy, max_steps=args.max_steps)  # pick_place has no gaps
    done, ends = defaultdict(int), defaultdict(lambda: defaultdict(int))
    successes = 0
    for seed in seeds:
        res = run_task_plan(known_runner, "pick_place", seed=seed)
        ok = bool(res.truth_success) and res.error is None
        successes += ok
        for p in res.primitives:
            done[p.label] += bool(p.truth_done)
            ends[p.label][p.ended_by] += 1
        print(
            f"seed {seed}: {'ok' if ok else 'fail'} "
            + " ".join(f"{int(bool(p.truth_done))}/{p.ended_by[:4]}" for p in res.primitives)
            + (f" ({res.error})" if res.error else ""),
            flush=True,
        )
    n = len(seeds)
    print(
        f"\ncheckpoint {ckpt} (n_action_steps {policy.config.n_action_steps})\n"
        f"training time: {train_s / 60:.1f} min"
    )
    for label, k in done.items():
        print(f"  {label:28s} done {k}/{n} ({100 * k / n:.0f}%)  ended by {dict(ends[label])}")
    print(f"end-to-end success on {n} held-out seeds: {successes}/{n} ({100 * successes / n:.0f}%)")


if __name__ == "__main__":
    main()
