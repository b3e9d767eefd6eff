"""Segmentation benchmark: boundary P/R/F1 at +-3 frames, per-frame label accuracy, VLM calls.

    python benchmarks/segmentation.py --work /tmp/segbench --episodes 50 [--vlm sim_exact]

Records `--episodes` scripted sim demos per base task with `insight sim record` and ingests them
with `insight ingest` (both skipped when already there), then segments every demo with each
method exactly as `insight segment` does. `--vlm` names the VLM preset (default `sim`, the
fallible one): it plans for every method and places the `vlm` method's boundaries. Ground truth
(`/insight/ground_truth` in the source MCAP, via `insight.ingest.read_ground_truth`) is read only in
`score`, after segmentation. A second table puts the methods side by side per true label: the share
of its frames labeled right, and the boundaries where it starts found within the tolerance
(hits/boundaries).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

TASKS = ("pick_place", "bottle_pick_place_side", "bottle_pick_place_top", "drawer_open", "scoop")
METHODS = ("aligner", "aligner-rules", "vlm")
TOLERANCE = 3


def ensure_dataset(store, task: str, work: Path, episodes: int) -> str:
    """`task@latest` in the store, recording and ingesting demos first if needed."""
    if store.versions(task):
        return task
    mcap = work / "mcap" / task
    if len(list(mcap.glob("*.mcap"))) < episodes:
        subprocess.run(
            [
                sys.executable,
                "-m",
                "insight.cli.main",
                "sim",
                "record",
                "--task",
                task,
                "--episodes",
                str(episodes),
                "--out",
                str(mcap),
            ],
            check=True,
        )
    subprocess.run(
        [
            sys.executable,
            "-m",
            "insight.cli.main",
            "ingest",
            str(mcap),
            "-d",
            task,
            "--no-prefect",
            "--store",
            str(store.root),
        ],
        check=True,
    )
    return task


@dataclass
class Score:
    tp: int = 0
    n_pred: int = 0
    n_true: int = 0
    frames_ok: int = 0
    frames: int = 0
    demos: int = 0
    vlm_calls: int = 0
    failed: list[str] = field(default_factory=list)
    seconds: float = 0.0
    label_ok: Counter = field(default_factory=Counter)  # true label -> frames labeled right
    label_n: Counter = field(default_factory=Counter)
    starts_hit: Counter = field(default_factory=Counter)  # label -> its start boundaries found
    starts_n: Counter = field(default_factory=Counter)

    def add(self, other: Score) -> None:
        for f in (
            "tp",
            "n_pred",
            "n_true",
            "frames_ok",
            "frames",
            "demos",
            "vlm_calls",
            "seconds",
            "label_ok",
            "label_n",
            "starts_hit",
            "starts_n",
        ):
            setattr(self, f, getattr(self, f) + getattr(other, f))
        self.failed += other.failed

    def row(self) -> dict[str, str]:
        p = self.tp / self.n_pred if self.n_pred else 0.0
        r = self.tp / self.n_true if self.n_true else 0.0
        f1 = 2 * p * r / (p + r) if p + r else 0.0
        return {
            "P": f"{p:.3f}",
            "R": f"{r:.3f}",
            "F1": f"{f1:.3f}",
            "label_acc": f"{self.frames_ok / max(self.frames, 1):.3f}",
            "vlm/demo": f"{self.vlm_calls / max(self.demos, 1):.2f}",
            "demos": str(self.demos),
            "failed": str(len(self.failed)),
            "s/demo": f"{self.seconds / max(self.demos + len(self.failed), 1):.3f}",
        }


def _match(pred: list[int], true: list[int], tol: int) -> set[int]:
    """Indices of the true boundaries matched one-to-one within tol (greedy by distance)."""
    pairs = sorted(
        (abs(p - t), i, j)
        for i, p in enumerate(pred)
        for j, t in enumerate(true)
        if abs(p - t) <= tol
    )
    used_p, used_t = set(), set()
    for _, i, j in pairs:
        if i not in used_p and j not in used_t:
            used_p.add(i), used_t.add(j)
    return used_t


def score(score_: Score, res, source: dict) -> None:
    """Compare one result with the demo's recorded ground truth (the only place it is read)."""
    from insight.ingest import read_ground_truth

    offset, n = int(source.get("frame_offset", 0)), res.num_frames
    truth = []
    for seg in read_ground_truth(source["source"]):
        a, b = max(0, seg["start_frame"] - offset), min(n, seg["end_frame"] - offset)
        if b > a:
            truth.append((seg["label"], a, b))
    true_b = [a for _, a, _ in truth[1:]]
    pred_b = res.boundaries()
    hits = _match(pred_b, true_b, TOLERANCE)
    score_.tp += len(hits)
    for j, (lab, _, _) in enumerate(truth[1:]):
        score_.starts_n[lab] += 1
        score_.starts_hit[lab] += j in hits
    score_.n_pred += len(pred_b)
    score_.n_true += len(true_b)
    labels = np.array(res.frame_labels(), dtype=object)
    true_labels = np.full(n, None, dtype=object)
    for lab, a, b in truth:
        true_labels[a:b] = lab
    covered = true_labels != None  # noqa: E711 - object array comparison
    score_.frames_ok += int((labels[covered] == true_labels[covered]).sum())
    score_.frames += int(covered.sum())
    for lab, a, b in truth:
        score_.label_ok[lab] += int((labels[a:b] == lab).sum())
        score_.label_n[lab] += b - a


def run_method(store, ref: str, method: str, vlm_preset: str = "sim") -> Score:
    from insight.ingest.sources import episode_sources
    from insight.segmentation import Planning, SegmentationError, load_config, segment_episode
    from insight.segmentation.episodes import decode_episode, read_episodes
    from insight.vlm import load_vlm_preset, make_vlm

    cfg = load_config()
    if method == "aligner-rules":  # signatures from label words only, no task spec
        cfg = cfg.model_copy(update={"use_task_specs": False})
    vlm = make_vlm(load_vlm_preset(vlm_preset))  # the plan for every method; boundaries for vlm
    planning = Planning(vlm, cfg)  # no store: no plan reuse across methods
    ds = store.open_dataset(ref)
    sources = {s["episode_index"]: s for s in episode_sources(store, ref)}
    out = Score()
    algo = "vlm" if method == "vlm" else "aligner"
    for ep in read_episodes(ds):
        plan = planning.primitives(ep.instruction)  # one call per instruction (cached)
        before = len(vlm.ledger.records)
        t0 = time.perf_counter()
        frames = decode_episode(ds, ep, cfg.vlm.camera) if algo == "vlm" else None
        try:
            res = segment_episode(ep, plan, algo, cfg, vlm=vlm, frames=frames)
        except SegmentationError as e:
            out.failed.append(f"episode {ep.index}: {e}")
            continue
        finally:
            out.seconds += time.perf_counter() - t0
        out.vlm_calls += len(vlm.ledger.records) - before
        out.demos += 1
        score(out, res, sources[ep.index])
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=Path("/tmp/insight-segbench"))
    ap.add_argument("--store", type=Path, default=None, help="default: <work>/store")
    ap.add_argument("--episodes", type=int, default=50)
    ap.add_argument("--tasks", nargs="+", default=list(TASKS))
    ap.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    ap.add_argument(
        "--vlm",
        default="sim",
        metavar="PRESET",
        help="configs/vlm preset: sim (default, fallible), sim_exact, sim_doubled",
    )
    args = ap.parse_args()
    from insight.storage import open_store

    store = open_store(args.store or args.work / "store")
    print(f"VLM preset {args.vlm}, boundaries scored at +-{TOLERANCE} frames")
    cols = ["P", "R", "F1", "label_acc", "vlm/demo", "demos", "failed", "s/demo"]
    print(f"{'task':24s} {'method':14s} " + " ".join(f"{c:>9s}" for c in cols))
    totals = {m: Score() for m in args.methods}
    for task in args.tasks:
        ref = ensure_dataset(store, task, args.work, args.episodes)
        for method in args.methods:
            s = run_method(store, ref, method, args.vlm)
            totals[method].add(s)
            print(f"{task:24s} {method:14s} " + " ".join(f"{v:>9s}" for v in s.row().values()))
            for msg in s.failed[:3]:
                print(f"    failed {msg}")
    for method, t in totals.items():
        print(f"{'ALL':24s} {method:14s} " + " ".join(f"{v:>9s}" for v in t.row().values()))
    print_per_label(totals)


def print_per_label(totals: dict[str, Score]) -> None:
    """Per true label, each method: frame accuracy and its start boundaries found."""
    labels = sorted({lab for t in totals.values() for lab in t.label_n})
    print(
        f"\n{'true label':40s} "
        + " ".join(f"{m + ' acc':>16s} {'starts hit':>11s}" for m in totals)
    )
    for lab in labels:
        cells = []
        for t in totals.values():
            acc = t.label_ok[lab] / t.label_n[lab] if t.label_n[lab] else float("nan")
            hit = f"{t.starts_hit[lab]}/{t.starts_n[lab]}" if t.starts_n[lab] else "-"
            cells.append(f"{acc:>16.3f} {hit:>11s}")
        print(f"{lab[:40]:40s} " + " ".join(cells))


if __name__ == "__main__":
    main()
