"""Write cached episodes as a LeRobot v3 dataset, each file written once.

lerobot's own recording writer (`add_frame`/`save_episode`) is built for live capture: per frame it
validates and queues, per episode it runs a per-row `datasets.map`, and it re-muxes the growing
video file on every episode, so an offline ingest ran at a fifth of the encoder's speed. Here each
episode's videos and image stats come from the cache, made with lerobot's encoder settings when the
file was decoded (`insight.ingest.media`); each video file is concatenated once with lerobot's
`concatenate_video_files`, each parquet file written once, and the metadata (episodes, tasks,
stats, info) goes through `LeRobotDatasetMetadata` as lerobot's writer does it.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa

from insight.ingest.cache import FileManifest, load_columns, load_media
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
class _Episode:
    """One episode to write: frame columns, per-feature stats, one temporary mp4 per camera."""

    columns: dict[str, np.ndarray]
    task: str
    stats: dict[str, dict]
    videos: dict[str, Path]


def _episode(
    m: FileManifest, index: int, start: int, task_index: int, fps: int, features: dict, tmp: Path
) -> _Episode:
    """Episode `index`, whose first frame is dataset frame `start`: its columns, stats and
    videos."""
    from lerobot.datasets.compute_stats import compute_episode_stats

    state, action = load_columns(m)
    n = len(state)
    columns = {
        "observation.state": state,
        "action": action,
        "timestamp": (np.arange(n) / fps).astype(np.float32),
        "frame_index": np.arange(n),
        "episode_index": np.full(n, index),
        "index": np.arange(start, start + n),
        "task_index": np.full(n, task_index),
    }
    stats = compute_episode_stats(columns, features)
    videos = {}
    for cam, media in load_media(m).items():
        key = image_key(cam)
        videos[key] = tmp / f"{index:06d}.{cam}.mp4"
        videos[key].write_bytes(media.video)
        stats[key] = media.stats
    return _Episode(columns, m.task, stats, videos)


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


def _table(columns: dict[str, np.ndarray], schema) -> pa.Table:
    """One episode's frame table in the dataset's arrow schema (the one `datasets` gives it, its
    features in the metadata), built straight from the arrays: `datasets.Dataset.from_dict`
    fingerprints every column with dill, a tenth of a second per ten episodes."""
    arrays = []
    for f in schema:
        v = columns[f.name]
        arrays.append(
            pa.FixedSizeListArray.from_arrays(pa.array(v.ravel()), type=f.type)
            if v.ndim == 2
            else pa.array(v, type=f.type)
        )
    return pa.Table.from_arrays(arrays, schema=schema)


def _write_data(meta, episodes: list[_Episode]) -> list[dict]:
    """Write the frame table, one parquet file per (chunk, file); each episode's data metadata."""
    import pyarrow.parquet as pq
    from lerobot.datasets.feature_utils import get_hf_features_from_features

    schema = get_hf_features_from_features(meta.features).arrow_schema
    tables = [_table(e.columns, schema) for e in episodes]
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
) -> Path:
    """One episode per manifest, in order, into `root` (which must not exist); returns `root`.

    An error removes nothing here, the caller's staging directory is discarded whole.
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
    tmp = Path(tempfile.mkdtemp(dir=root, prefix=".videos-"))
    try:
        episodes: list[_Episode] = []
        for i, m in enumerate(manifests):
            episodes.append(_episode(m, i, starts[i], task_index[i], fps, numeric, tmp))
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
