"""Reading source episodes (tables, decoded video frames) from a LeRobot dataset."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from insight.storage.hashing import file_sha256


@dataclass(frozen=True)
class SourceEpisode:
    """One demo's tables (what the aligners need)."""

    index: int
    instruction: str
    state: np.ndarray  # (T, 7)
    action: np.ndarray  # (T, 7)
    timestamp: np.ndarray  # (T,) seconds from the episode start, as stored

    def __len__(self) -> int:
        return len(self.state)


def read_episodes(ds, indices: list[int] | None = None) -> list[SourceEpisode]:
    """Episodes of a LeRobotDataset (all by default), tables only.

    Read as Arrow, not through `datasets`' numpy formatter: that formatter imports torchcodec
    when it is in sys.modules, and a torchcodec import that fails (no system FFmpeg) while
    another thread is mid-import raises in segmentation's task threads.
    """
    cols = ds.hf_dataset.with_format("arrow").select_columns(
        ["observation.state", "action", "timestamp", "episode_index", "task_index"]
    )
    if indices is None:
        table = cols[:]
    else:
        rows = [
            r
            for i in indices
            for r in range(
                int(ds.meta.episodes[i]["dataset_from_index"]),
                int(ds.meta.episodes[i]["dataset_to_index"]),
            )
        ]
        table = cols[rows]
    return episodes_from_table(ds, table)


def task_labels(meta) -> dict[int, str]:
    """A LeRobot dataset's task index -> task string (the primitive label)."""
    return {int(i): str(t) for t, i in zip(meta.tasks.index, meta.tasks["task_index"], strict=True)}


def episodes_from_table(ds, table) -> list[SourceEpisode]:
    """Split an Arrow table of `ds`'s frames (with state, action, timestamp, episode and task
    indices) into episodes; for a caller that already read the table for its own columns."""
    tasks = task_labels(ds.meta)
    ep_col = arrow_column(table, "episode_index")
    state = arrow_column(table, "observation.state").astype(np.float32)
    action = arrow_column(table, "action").astype(np.float32)
    task_col = arrow_column(table, "task_index")
    stamp = arrow_column(table, "timestamp").astype(np.float64)
    out = []
    for ep in sorted(set(ep_col.tolist())):
        rows = np.nonzero(ep_col == ep)[0]
        task = tasks[int(task_col[rows[0]])]
        out.append(SourceEpisode(int(ep), task, state[rows], action[rows], stamp[rows]))
    return out


def arrow_column(table, name: str) -> np.ndarray:
    """An Arrow column as numpy: (rows,) for scalars, (rows, dim) for fixed-size vectors."""
    col = table.column(name).combine_chunks()
    if hasattr(col, "flatten") and hasattr(col.type, "value_type"):  # list / fixed-size list
        return col.flatten().to_numpy(zero_copy_only=False).reshape(len(col), -1)
    return col.to_numpy(zero_copy_only=False)


def decode_episode(ds, ep: SourceEpisode, key: str, frames: list[int] | None = None) -> np.ndarray:
    """Decoded frames (N, H, W, 3) uint8 of one camera for an episode (all frames by default).

    Frames are fetched by timestamp exactly as LeRobot's reader does for single items, so a
    frame decoded here is the frame a training sample at that index sees.
    """
    from lerobot.datasets.video_utils import decode_video_frames

    idx = range(len(ep)) if frames is None else frames
    from_ts = float(ds.meta.episodes[ep.index][f"videos/{key}/from_timestamp"])
    ts = [from_ts + float(ep.timestamp[i]) for i in idx]
    path = Path(ds.root) / ds.meta.get_video_file_path(ep.index, key)
    out = decode_video_frames(path, ts, ds.tolerance_s, "pyav", return_uint8=True)
    return out.permute(0, 2, 3, 1).numpy()


@lru_cache(maxsize=64)
def _file_hash(path: str) -> str:
    return file_sha256(Path(path))


def episode_hash(ds, ep: SourceEpisode) -> str:
    """Content identity of an episode: its tables, instruction and video bytes/timestamps."""
    h = hashlib.sha256()
    h.update(ep.instruction.encode() + b"\0" + str(ds.fps).encode())
    h.update(np.ascontiguousarray(ep.state).tobytes() + np.ascontiguousarray(ep.action).tobytes())
    meta = ds.meta.episodes[ep.index]
    for key in ds.meta.video_keys:
        path = Path(ds.root) / ds.meta.get_video_file_path(ep.index, key)
        h.update(f"{key}:{_file_hash(str(path))}:{meta[f'videos/{key}/from_timestamp']}".encode())
    return h.hexdigest()[:32]
