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
    """Episodes of a LeRobotDataset (all by default), tables only."""
    cols = ds.hf_dataset.with_format("numpy").select_columns(
        ["observation.state", "action", "timestamp", "episode_index", "task_index"])
    if indices is None:
        table = cols[:]
    else:
        rows = [r for i in indices for r in range(int(ds.meta.episodes[i]["dataset_from_index"]),
                                                  int(ds.meta.episodes[i]["dataset_to_index"]))]
        table = cols[rows]
    tasks = {int(i): str(t) for t, i in zip(ds.meta.tasks.index, ds.meta.tasks["task_index"])}
    ep_col = np.asarray(table["episode_index"])
    state = np.stack(table["observation.state"]).astype(np.float32)
    action = np.stack(table["action"]).astype(np.float32)
    task_col = np.asarray(table["task_index"])
    stamp = np.asarray(table["timestamp"], dtype=np.float64)
    out = []
    for ep in sorted(set(ep_col.tolist())):
        rows = np.nonzero(ep_col == ep)[0]
        task = tasks[int(task_col[rows[0]])]
        out.append(SourceEpisode(int(ep), task, state[rows], action[rows], stamp[rows]))
    return out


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
