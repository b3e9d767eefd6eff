"""Trials to the first N accepted, over independent draws of the VLM's errors and the trial scenes.

    python benchmarks/acquisition_draws.py --skill twist --store STORE \
        --base bottle_pick_place-primitives@v1 --checkpoint bottle_pick_place-primitives-policy@v1 \
        [--draws 10] [--target 20] [--max-trials 60]

One flywheel run gives one count of trials to its target (the paper's 23 for twist, 31 for pour),
but that count is one draw: which proposals the fallible VLM gets wrong and which scenes the trials
start from. Draw k runs the same acquisition (no retraining, no evaluation) with the skill's VLM
preset at `sim.seed` k and the trial seeds moved by k * 1000 (draw 0 is the standard run, so its
count is the one `benchmarks/flywheel.py` prints). Prints each draw's trials, accepted trials, true
successes (sim truth, for scoring only) and the oracle's false rejections, then the median and
range of trials-to-target and how many draws reach it within the paper's count. Each draw
publishes its acquired dataset into --store: use a copy of a store, not the one a chain reads.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

import yaml

from insight.acquisition.skill import load_skill
from insight.flows.acquire import acquire

#: the paper's trials to its accepted count (Table: primitive-acquisition statistics; sec. 4)
PAPER = {"twist": (20, 23), "pour": (20, 31), "drawer_close": (70, 82)}
SEED_STRIDE = 1000  # trial seeds per draw: disjoint from the next draw's and from evaluation's


def draw_presets(skill: str, draw: int, root: Path) -> str:
    """A skill preset that differs from `skill` only in its VLM's seed and its trial seeds; draw 0
    is `skill` itself, so its trials are the flywheel's (and come from its cache)."""
    if draw == 0:
        return skill
    cfg = load_skill(skill)
    vlm = root / f"vlm-{draw}.yaml"
    vlm.write_text(yaml.safe_dump({"extends": cfg.vlm, "sim": {"seed": draw}}))
    path = root / f"{cfg.name}-draw{draw}.yaml"
    path.write_text(
        yaml.safe_dump(
            {
                "extends": skill,
                "name": cfg.name,
                "vlm": str(vlm),
                "trial_seed_offset": cfg.trial_seed_offset + SEED_STRIDE * draw,
            }
        )
    )
    return str(path)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skill", default="twist")
    ap.add_argument("--store", required=True, help="a store (copy) holding --base and --checkpoint")
    ap.add_argument("--base", required=True, help="segmented base dataset NAME@vN")
    ap.add_argument("--checkpoint", required=True, help="policy NAME@vN that runs known steps")
    ap.add_argument("--draws", type=int, default=10)
    ap.add_argument("--target", type=int, default=20)
    ap.add_argument("--max-trials", type=int, default=60)
    args = ap.parse_args()
    if args.draws < 1 or args.draws * SEED_STRIDE > 800_000:
        ap.error(f"--draws: expected 1..800, got {args.draws}")

    rows = []
    with tempfile.TemporaryDirectory(prefix="insight-draws-") as tmp:
        for k in range(args.draws):
            m = acquire(
                skill=draw_presets(args.skill, k, Path(tmp)),
                checkpoint=args.checkpoint,
                base=args.base,
                max_trials=args.max_trials,
                target_successes=args.target,
                store=args.store,
            )
            o = m.oracle
            reached = m.accepted >= args.target
            rows.append((k, m.trials, m.accepted, o, reached))
            truth = f"{o.true_successes}" if o else "-"
            missed = f"{o.true_successes - o.true_positives}" if o else "-"
            print(
                f"draw {k}: trials {m.trials}, accepted {m.accepted}"
                f"{'' if reached else ' (target not reached)'}, true successes {truth}, "
                f"oracle false rejections {missed}",
                flush=True,
            )

    counts = [t for _, t, _, _, reached in rows if reached]
    short = len(rows) - len(counts)
    print(f"\n{args.skill}: trials to {args.target} accepted over {len(rows)} draws")
    for k, trials, acc, _o, reached in rows:
        yield_ = f"{100 * acc / trials:.0f}%" if trials else "-"
        print(f"  draw {k}: {trials if reached else f'>{trials}'} (yield {yield_})")
    if counts:
        print(
            f"  median {statistics.median(counts):g}, range {min(counts)}-{max(counts)}"
            + (f"; {short} draws did not reach it in {args.max_trials}" if short else "")
        )
    if args.skill in PAPER:
        n, paper = PAPER[args.skill]
        if n == args.target:
            within = sum(t <= paper for t in counts)
            print(f"  paper: {n} in {paper} trials; {within} of {len(rows)} draws within {paper}")
        else:
            print(f"  paper: {n} accepted in {paper} trials (a different target)")


if __name__ == "__main__":
    main()
