"""Training throughput: steps/s of `insight train` against a bare loop over the same model and \
batches.

    .venv/bin/python benchmarks/train_speed.py --work /tmp/insight-segbench --steps 200

Segments the `pick_place` demos of the segmentation benchmark's store with the aligner (recording
and ingesting them first if needed), then measures in one run, wall and CPU time per step:
- data: a run set up as `insight train` sets it up, drawing batches from its data loader, then
  preprocessing them (normalization, label prompts), each timed alone;
- bare: that run's model and optimizer updating (forward, backward, clip, step) over the
  preprocessed batches held in memory, cycled; half its steps before ours, half after, since the
  load of a shared machine drifts;
- ours: `insight.policy.training.train`, what `insight train` runs, timed between `on_step` calls
  (set-up, the first `--warmup` steps, the final checkpoint and publishing excluded).
The ratio bare/ours is the pipeline's overhead; the data share is (loader + preprocessor) / ours.
"""

from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

SOURCE = "pick_place"
HELD = 50  # batches held in memory for the bare loop (cycled)


def ensure_primitives(store, work: Path, episodes: int) -> str:
    """`pick_place-primitives` in the store, segmenting (and recording) the demos if needed."""
    from segmentation import ensure_dataset

    from insight.segmentation import segment_dataset
    from insight.vlm import load_vlm_preset, make_vlm

    out = f"{SOURCE}-primitives"
    if not store.versions(out):
        src = ensure_dataset(store, SOURCE, work, episodes)
        segment_dataset(store, src, out, method="aligner", vlm=make_vlm(load_vlm_preset("sim")))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=Path("/tmp/insight-segbench"))
    ap.add_argument("--episodes", type=int, default=8, help="demos to record when there are none")
    ap.add_argument("--preset", default="cpu-small")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--warmup", type=int, default=10)
    ap.add_argument(
        "--threads",
        type=int,
        default=None,
        help="torch intra-op threads for both loops (default: torch's, one per core)",
    )
    args = ap.parse_args()
    logging.disable(logging.WARNING)
    import torch

    if args.threads:
        torch.set_num_threads(args.threads)

    from lerobot.utils.utils import cycle

    from insight.policy.training import prepare, train, update
    from insight.storage import open_store

    store = open_store(args.work / "store")
    data = ensure_primitives(store, args.work, args.episodes)
    n = args.steps - args.warmup - 1  # timed steps: from the end of the warm-up to the last but one

    s = prepare(data, args.preset, steps=args.steps, store=store, out="bench-train-speed-bare")
    it = cycle(s.loader)
    t = time.perf_counter()
    raw = [next(it) for _ in range(HELD)]
    loader = (time.perf_counter() - t) / HELD
    t = time.perf_counter()
    batches = [s.pre(b) for b in raw]
    pre = (time.perf_counter() - t) / HELD
    s.policy.train()
    for k in range(args.warmup):
        update(s, batches[k % HELD])

    def bare(steps: int) -> tuple[float, float]:
        t, c = time.perf_counter(), time.process_time()
        for k in range(steps):
            update(s, batches[k % HELD])
        return time.perf_counter() - t, time.process_time() - c

    before = bare(n // 2)  # the bare loop runs before and after ours: the machine's load drifts
    marks: dict[int, tuple[float, float]] = {}
    t_run = time.perf_counter()
    train(
        data,
        args.preset,
        steps=args.steps,
        store=store,
        out="bench-train-speed",
        on_step=lambda step, _: marks.__setitem__(step, (time.perf_counter(), time.process_time())),
    )
    t_run = time.perf_counter() - t_run
    after = bare(n - n // 2)
    ours = [(marks[args.steps - 1][i] - marks[args.warmup][i]) / n for i in (0, 1)]
    base = [(before[i] + after[i]) / n for i in (0, 1)]

    batch = s.tcfg.batch_size
    print(
        f"{args.preset} on {data}: batch {batch}, {n} timed steps, "
        f"torch threads {torch.get_num_threads()}"
    )
    print(
        f"insight train          : {1 / ours[0]:7.2f} steps/s  {1000 * ours[0]:7.1f} ms/step wall, "
        f"{1000 * ours[1]:7.1f} ms CPU "
        f"(whole run {t_run:.1f} s: set-up, steps, checkpoint, publish)"
    )
    print(
        f"bare loop, in memory   : {1 / base[0]:7.2f} steps/s  {1000 * base[0]:7.1f} ms/step wall, "
        f"{1000 * base[1]:7.1f} ms CPU"
    )
    print(f"ratio ours / bare      : {base[0] / ours[0]:7.2f} wall, {base[1] / ours[1]:.2f} CPU")
    print(
        f"data loader            : {1000 * loader:7.1f} ms/batch ({loader / ours[0]:.1%} of a step)"
    )
    print(f"preprocessor           : {1000 * pre:7.1f} ms/batch ({pre / ours[0]:.1%} of a step)")


if __name__ == "__main__":
    main()
