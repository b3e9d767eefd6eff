"""Write cached episodes as a LeRobot v3 dataset: episodes encoded in parallel, each file written
once.

lerobot's own recording writer (`add_frame`/`save_episode`) is built for live capture: per frame it
validates and queues, per episode it runs a per-row `datasets.map`, and it re-muxes the growing
video file on every episode, so an offline ingest ran at a fifth of the encoder's speed. Here each
episode's cameras are encoded straight from the cached arrays on a thread pool (PyAV releases the
GIL) with lerobot's encoder settings, each video file is concatenated once with lerobot's
`concatenate_video_files`, each parquet file written once, and the metadata (episodes, tasks,
stats, info) goes through `LeRobotDatasetMetadata` as lerobot's writer does it.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from insight.ingest.cache import FileManifest, load_episode
from insight.robots.base import ACTION_NAMES, STATE_NAMES

ROBOT_TYPE = "insight_ee"


def image_key(camera: str) -> str:
    return f"observation.images.{camera}"


def dataset_features(cameras: dict[str, list[int]]) -> dict:
    feats: dict = {
        "observation.state": {"dtype": "float32", "shape": (7,), "names": list(STATE_NAMES)},
        "action": {"dtype": "float32", "shape": (7,), "names": list(ACTION_NAMES)},
    }
    for name, (h, w) in sorted(cameras.items()):
        feats[image_key(name)] = {
            "dtype": "video",
            "shape": (h, w, 3),
            "names": ["height", "width", "channels"],
        }
    return feats


@dataclass
class _Encoded:
    """One episode after its worker: frame columns, per-feature stats, one temporary mp4 per
    camera."""

    columns: dict[str, np.ndarray]
    task: str
    stats: dict[str, dict]
    videos: dict[str, Path]


def _encode_video(frames: np.ndarray, path: Path, fps: int, encoder) -> None:
    """Encode (N, H, W, 3) uint8 frames as lerobot's streaming encoder does (same codec options,
    pts)."""
    import av

    with av.open(str(path), "w") as out:
        stream = out.add_stream(
            encoder.vcodec, fps, options=encoder.get_codec_options(as_strings=True)
        )
        stream.pix_fmt = encoder.pix_fmt
        stream.height, stream.width = frames.shape[1:3]
        stream.time_base = Fraction(1, fps)
        for k, img in enumerate(frames):
            frame = av.VideoFrame.from_ndarray(img, format="rgb24")
            frame.pts, frame.time_base = k, Fraction(1, fps)
            out.mux(stream.encode(frame))
        out.mux(stream.encode())


def _image_stats(frames: np.ndarray) -> dict:
    """Per-channel stats in [0, 1] over sampled frames, as lerobot's `compute_episode_stats` for
    videos."""
    from lerobot.datasets.compute_stats import (
        auto_downsample_height_width,
        get_feature_stats,
        sample_indices,
    )

    picked = sample_indices(len(frames))
    imgs = np.stack([auto_downsample_height_width(frames[i].transpose(2, 0, 1)) for i in picked])
    stats = get_feature_stats(imgs, axis=(0, 2, 3), keepdims=True)
    return {k: v if k == "count" else np.squeeze(v / 255.0, axis=0) for k, v in stats.items()}


def _encode_episode(
    m: FileManifest,
    index: int,
    start: int,
    task_index: int,
    fps: int,
    features: dict,
    tmp: Path,
    encoder,
) -> _Encoded:
    """Episode `index`, whose first frame is dataset frame `start`: its columns, stats and
    videos."""
    from lerobot.datasets.compute_stats import compute_episode_stats

    ep = load_episode(m, fps)
    n = ep.num_frames
    columns = {
        "observation.state": ep.state,
        "action": ep.action,
        "timestamp": (np.arange(n) / fps).astype(np.float32),
        "frame_index": np.arange(n),
        "episode_index": np.full(n, index),
        "index": np.arange(start, start + n),
        "task_index": np.full(n, task_index),
    }
    stats = compute_episode_stats(columns, features)
    videos = {}
    for cam, frames in ep.images.items():
        key = image_key(cam)
        videos[key] = Path(tempfile.mkdtemp(dir=tmp)) / f"{cam}.mp4"
        _encode_video(frames, videos[key], fps, encoder)
        stats[key] = _image_stats(frames)
    return _Encoded(columns, ep.task, stats, videos)


def _files(sizes: list[float], limit_mb: float, chunks_size: int) -> list[tuple[int, int]]:
    """(chunk, file) of each episode in order: a new file once the next episode would reach the
    limit, lerobot's rule for both its data and its video files."""
    from lerobot.datasets.utils import update_chunk_file_indices

    out, at, used = [], (0, 0), 0.0
    for size in sizes:
        if used and used + size >= limit_mb:
            at, used = update_chunk_file_indices(*at, chunks_size), 0.0
        out.append(at)
        used += size
    return out


def _write_videos(meta, key: str, paths: list[Path]) -> list[dict]:
    """Concatenate the episodes' mp4s into the dataset's video files; each episode's video
    metadata."""
    from lerobot.datasets.video_utils import concatenate_video_files, get_video_duration_in_s

    sizes = [p.stat().st_size / 2**20 for p in paths]
    where = _files(sizes, meta.video_files_size_in_mb, meta.chunks_size)
    rows: list[dict] = []
    offset: dict[tuple[int, int], float] = {}
    for p, (chunk, file) in zip(paths, where, strict=True):
        start = offset.get((chunk, file), 0.0)
        offset[(chunk, file)] = start + get_video_duration_in_s(p)
        rows.append(
            {
                f"videos/{key}/chunk_index": chunk,
                f"videos/{key}/file_index": file,
                f"videos/{key}/from_timestamp": start,
                f"videos/{key}/to_timestamp": offset[(chunk, file)],
            }
        )
    for chunk, file in dict.fromkeys(where):
        dst = meta.root / meta.video_path.format(video_key=key, chunk_index=chunk, file_index=file)
        dst.parent.mkdir(parents=True, exist_ok=True)
        group = [p for p, w in zip(paths, where, strict=True) if w == (chunk, file)]
        if len(group) == 1:
            shutil.move(group[0], dst)
        else:
            concatenate_video_files(group, dst)
    return rows


def _write_data(meta, episodes: list[_Encoded]) -> list[dict]:
    """Write the frame table, one parquet file per (chunk, file); each episode's data metadata."""
    import datasets
    import pyarrow as pa
    import pyarrow.parquet as pq
    from lerobot.datasets.feature_utils import get_hf_features_from_features

    hf_features = get_hf_features_from_features(meta.features)
    tables = [
        datasets.Dataset.from_dict(
            {k: e.columns[k] for k in hf_features}, features=hf_features
        ).with_format("arrow")[:]
        for e in episodes
    ]
    where = _files([t.nbytes / 2**20 for t in tables], meta.data_files_size_in_mb, meta.chunks_size)
    for chunk, file in dict.fromkeys(where):
        path = meta.root / meta.data_path.format(chunk_index=chunk, file_index=file)
        path.parent.mkdir(parents=True, exist_ok=True)
        group = pa.concat_tables(
            [t for t, w in zip(tables, where, strict=True) if w == (chunk, file)]
        )
        pq.write_table(group, path, compression="snappy", use_dictionary=True)
    return [
        {
            "data/chunk_index": c,
            "data/file_index": f,
            "dataset_from_index": int(e.columns["index"][0]),
            "dataset_to_index": int(e.columns["index"][-1]) + 1,
        }
        for (c, f), e in zip(where, episodes, strict=True)
    ]


def write_dataset(
    root: Path,
    repo_id: str,
    fps: int,
    manifests: list[FileManifest],
    on_episode: Callable[[int], None] | None = None,
    workers: int | None = None,
) -> Path:
    """One episode per manifest, in order, into `root` (which must not exist); returns `root`.

    Episodes are encoded `workers` at a time (default: one per core); an error removes nothing
    here, the caller's staging directory is discarded whole.
    """
    from lerobot.configs import rgb_encoder_defaults
    from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata

    meta = LeRobotDatasetMetadata.create(
        repo_id=repo_id,
        fps=fps,
        features=dataset_features(manifests[0].cameras),
        root=root,
        robot_type=ROBOT_TYPE,
        use_videos=True,
    )
    encoder = rgb_encoder_defaults()
    for task in dict.fromkeys(m.task for m in manifests):
        meta.save_episode_tasks([task])
    numeric = {k: ft for k, ft in meta.features.items() if ft["dtype"] != "video"}
    starts = np.cumsum([0] + [m.frames for m in manifests]).tolist()
    task_index = [meta.get_task_index(m.task) for m in manifests]
    tmp = Path(tempfile.mkdtemp(dir=root, prefix=".encode-"))

    def encode(i: int) -> _Encoded:
        return _encode_episode(
            manifests[i], i, starts[i], task_index[i], fps, numeric, tmp, encoder
        )

    try:
        episodes: list[_Encoded] = []
        with ThreadPoolExecutor(max_workers=workers or os.cpu_count() or 1) as pool:
            for i, e in enumerate(pool.map(encode, range(len(manifests)))):
                episodes.append(e)
                if on_episode:
                    on_episode(i)
        rows = _write_data(meta, episodes)
        for key in meta.video_keys:
            for row, r in zip(
                rows, _write_videos(meta, key, [e.videos[key] for e in episodes]), strict=True
            ):
                row.update(r)
            meta.update_video_info(key, video_encoder=encoder)
        for i, (e, row) in enumerate(zip(episodes, rows, strict=True)):
            meta.save_episode(i, len(e.columns["index"]), [e.task], e.stats, row)
        meta.finalize()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return root
