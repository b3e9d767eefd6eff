"""Ingest throughput: frames/s for N recordings, and the ratio to lerobot's video encoder alone.

    .venv/bin/python benchmarks/ingest.py --files 10 --frames 100 --size 64

Writes N synthetic recordings in the project's layout (two cameras), then measures in one run:
cold ingest (decode, encode each file's videos, write dataset), warm ingest (episode cache hit,
videos included: write only), and encoding the same frames alone with lerobot's
`encode_video_frames` (its default codec, two processes, as lerobot's writer encodes an episode's
cameras). PNG inputs for the encoder-only pass are written untimed; importing lerobot (once per
process, seconds here) is timed apart from both. `--repeat N` runs all three N times in turn (each
cold ingest into a new store) and prints each run's ratio and the best time of each: on a machine
shared with other jobs one run's ratio moves with their load. Runs after the first find the
modules their first ingest imported loaded.
"""

from __future__ import annotations

import argparse
import logging
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from PIL import Image


def _recording(path: Path, frames: int, size: int, seed: int) -> None:
    from insight.robots.base import Observation
    from insight.robots.recorder import DemoRecorder

    rng = np.random.default_rng(seed)
    base = rng.integers(0, 255, (size, size, 3), dtype=np.uint8)
    with DemoRecorder(path, task="benchmark", start_ns=1_700_000_000_000_000_000) as rec:
        for k in range(frames):
            state = np.array(
                [0.4 + 0.002 * k, 0.0, 0.3, np.pi, 0.0, 0.005 * k, float(k > frames // 2)],
                np.float32,
            )
            imgs = {c: np.roll(base, k + 7 * i, axis=1) for i, c in enumerate(("scene", "wrist"))}
            rec.write(
                Observation(state, imgs), np.r_[0.002, 0, 0, 0, 0, 0.005, float(k > frames // 2)]
            )


def _encode(job: tuple[Path, Path, int]) -> None:
    from lerobot.datasets.video_utils import encode_video_frames

    encode_video_frames(job[0], job[1], job[2], overwrite=True)


def _ingest(mcap: Path, store_root: Path) -> tuple[float, float, int]:
    """Cold and cached ingest of `mcap` into a new store: (seconds, seconds, dataset frames)."""
    from insight.ingest import ingest_files
    from insight.storage import open_store

    store = open_store(store_root)
    t = time.perf_counter()
    cold = ingest_files([mcap], "bench", store=store)
    t_cold = time.perf_counter() - t
    t = time.perf_counter()
    ingest_files([mcap], "bench", store=store)
    return t_cold, time.perf_counter() - t, cold.num_frames


def _encoder_inputs(mcap: Path, work: Path) -> list[tuple[Path, Path, int]]:
    """The recordings' dataset frames as PNG directories (lerobot's encoder input), one per
    camera."""
    from insight.ingest.decode import decode_file
    from insight.ingest.profile import load_profile

    jobs = []
    for f in sorted(mcap.glob("*.mcap")):
        for cam, imgs in decode_file(f, load_profile("insight"), fps=20).images.items():
            d = work / "png" / f"{f.stem}_{cam}"
            d.mkdir(parents=True)
            for k, img in enumerate(imgs):
                Image.fromarray(img).save(d / f"frame-{k:06d}.png", compress_level=1)
            jobs.append((d, work / "mp4" / f"{f.stem}_{cam}.mp4", 20))
    return jobs


def _encoder_alone(jobs: list[tuple[Path, Path, int]]) -> float:
    t = time.perf_counter()
    with ProcessPoolExecutor(max_workers=2) as pool:
        list(pool.map(_encode, jobs))
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--files", type=int, default=10)
    ap.add_argument("--frames", type=int, default=100)
    ap.add_argument("--size", type=int, default=64)
    ap.add_argument("--repeat", type=int, default=1, help="runs of all three; best of each")
    args = ap.parse_args()
    logging.disable(logging.WARNING)

    t = time.perf_counter()
    import lerobot.datasets.lerobot_dataset  # noqa: F401 - import cost, not throughput

    import insight.ingest  # noqa: F401

    t_import = time.perf_counter() - t

    work = Path(tempfile.mkdtemp(prefix="insight-bench-"))
    for i in range(args.files):
        _recording(work / "mcap" / f"demo_{i:03d}.mcap", args.frames, args.size, i)
    runs: list[tuple[float, float, float]] = []
    jobs: list[tuple[Path, Path, int]] = []
    for r in range(args.repeat):
        t_cold, t_warm, frames = _ingest(work / "mcap", work / f"store{r}")
        jobs = jobs or _encoder_inputs(work / "mcap", work)
        runs.append((t_cold, t_warm, _encoder_alone(jobs)))
        if args.repeat > 1:
            c, w, e = runs[-1]
            print(
                f"run {r + 1}: ingest {c:.2f} s, cached {w:.2f} s, encoder {e:.2f} s: "
                f"ratio {e / c:.2f} (cached: {e / w:.2f})"
            )
    t_cold, t_warm, t_enc = (min(x) for x in zip(*runs, strict=True))

    print(
        f"{args.files} files x {args.frames} recorded frames, 2 cameras {args.size}x{args.size}; "
        f"{frames} dataset frames" + (f"; best of {args.repeat} runs" if args.repeat > 1 else "")
    )
    print(f"ingest (decode + write dataset): {t_cold:7.2f} s  {frames / t_cold:8.1f} frames/s")
    print(f"ingest, cached episodes        : {t_warm:7.2f} s  {frames / t_warm:8.1f} frames/s")
    print(f"lerobot encoder alone          : {t_enc:7.2f} s  {frames / t_enc:8.1f} frames/s")
    print(f"ratio ingest / encoder frames/s: {t_enc / t_cold:7.2f} (cached: {t_enc / t_warm:.2f})")
    print(f"(importing lerobot and insight : {t_import:7.2f} s, once per process, in neither)")


if __name__ == "__main__":
    main()
