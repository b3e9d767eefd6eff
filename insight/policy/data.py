"""Training data: a segmented LeRobot dataset with the progress channel appended to the action.

The policy predicts an 8-D action: the dataset's 7-D `action` followed by its `progress` column.
Chunks are cut at primitive boundaries (the label changes or progress restarts): entries after a
boundary are marked as padding, so a chunk never teaches the next primitive's motion. Their
progress target is 1.0 ("the primitive has ended by then"): labels inside a segment stay in
[0, 1) as in the paper, and a policy that also learns progress on padded entries (film_cnn's
`progress_index`) predicts where its primitive ends even when a short segment's last label,
(n-1)/n, is below the 0.95 threshold.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Literal

import numpy as np
import torch
import torch.nn.functional as F
from lerobot.configs import FeatureType, PolicyFeature
from lerobot.datasets.lerobot_dataset import LeRobotDataset, LeRobotDatasetMetadata
from lerobot.utils.feature_utils import dataset_to_policy_features

ACTION, PROGRESS, STATE = "action", "progress", "observation.state"
ACTION_DIM = 8  # 7 robot action dims + progress
PROGRESS_INDEX = ACTION_DIM - 1
#: where a locked gap stops along its axis (`MotionEnvelope.end`)
GapEnd = Literal["farthest", "median"]


def open_meta(root: Path) -> LeRobotDatasetMetadata:
    meta = LeRobotDatasetMetadata(repo_id=f"insight/{Path(root).name}", root=root)
    missing = {ACTION, PROGRESS, STATE} - set(meta.features)
    if missing:
        raise ValueError(
            f"dataset {root} lacks {sorted(missing)}: train on a segmented dataset (with progress)"
        )
    return meta


def vocabulary(meta: LeRobotDatasetMetadata) -> list[str]:
    """The primitive labels (task strings) the dataset holds."""
    return sorted(str(t) for t in meta.tasks.index)


@dataclass(frozen=True)
class MotionEnvelope:
    """Where one primitive's training episodes moved: the motion dims (0-5: dx dy dz drx dry drz)
    any of its actions moves, per dim the least and most an episode's summed actions reached
    (m, rad), and each episode's net travel (its summed actions). A demonstrated primitive moves
    all six (a person's hand is never still on any axis); an acquired gap, executed by the
    single-axis controller, moves one, as far as the proposals that were accepted asked.

    `end` says where a run of the primitive stops along its axis: "farthest", where the farthest
    episode got; "median", at the median episode's net travel. The accepted magnitudes of a gap
    are all ones that worked in their own trial's scene; the farthest is the most extreme of
    them (a pour accepted 105-145 deg forward tilts; scripted, 143 deg poured on 8 of 10 seeds
    from the side of the bowl and 7 of 10 from 0.5 cm past it, where beans fell short, 120 deg on
    10 of 10 from 1.5 cm short of it to 1.5 cm past: scripts/probe_pour_window.py), the median the
    most typical, and robust to a false accept. It suits gaps whose magnitude belongs to the
    object (a thread's turn, a pour's tilt) rather than to the scene (a drawer's opening), where
    learned progress must end the run anyway."""

    axes: tuple[int, ...]
    low: tuple[float, ...]  # (6,)
    high: tuple[float, ...]  # (6,)
    nets: tuple[tuple[float, ...], ...] = ()  # each episode's summed action, (6,) each
    end: GapEnd = "farthest"

    def __post_init__(self) -> None:
        if self.end == "median" and not self.nets:
            raise ValueError("a median-ending envelope needs its episodes' net travel (nets)")

    def merged(self, other: MotionEnvelope) -> MotionEnvelope:
        return MotionEnvelope(
            tuple(sorted(set(self.axes) | set(other.axes))),
            tuple(np.minimum(self.low, other.low).tolist()),
            tuple(np.maximum(self.high, other.high).tolist()),
            self.nets + other.nets,
            self.end,
        )

    def ending(self, end: GapEnd) -> MotionEnvelope:
        return replace(self, end=end)

    def unbounded(self) -> MotionEnvelope:
        """The same axes, any travel along them."""
        return replace(self, low=(-np.inf,) * 6, high=(np.inf,) * 6, end="farthest")

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(least, most) summed travel per dim a run may reach: the episodes' range, with the side
        the median net travel lies on brought in to it where `end` is "median"."""
        lo, hi = np.asarray(self.low, float), np.asarray(self.high, float)
        if self.end == "median":
            stop = np.median(np.asarray(self.nets, float), axis=0)
            lo, hi = (
                np.where(stop < 0, np.maximum(lo, stop), lo),
                np.where(stop > 0, np.minimum(hi, stop), hi),
            )
        return lo, hi

    def clip(self, action: np.ndarray, travelled: np.ndarray) -> np.ndarray:
        """`action` on this envelope's axes only (the gripper passes), cut where it would take
        the summed travel past either bound (a little motion back past the start included)."""
        lo, hi = self.bounds()
        out = np.zeros_like(action)
        out[6:] = action[6:]
        for d in self.axes:
            out[d] = np.clip(action[d], lo[d] - travelled[d], hi[d] - travelled[d])
        return out

    def reached(self, travelled: np.ndarray, tol: float = 1e-6) -> bool:
        """Whether the summed travel is at a nonzero bound of some axis (an axis the episodes
        moved in one direction only ends on that side; the start side only cuts)."""
        lo, hi = self.bounds()
        return any(
            (hi[d] > tol and travelled[d] >= hi[d] - tol)
            or (lo[d] < -tol and travelled[d] <= lo[d] + tol)
            for d in self.axes
        )


def motion_envelopes(root: Path) -> dict[str, MotionEnvelope]:
    """Per label, the `MotionEnvelope` of its episodes in the dataset at `root`."""
    import pyarrow.parquet as pq

    from insight.segmentation.episodes import arrow_column, task_labels

    names = task_labels(open_meta(root))
    out: dict[str, MotionEnvelope] = {}
    for f in sorted((Path(root) / "data").rglob("*.parquet")):
        table = pq.read_table(f, columns=[ACTION, "task_index", "episode_index"])
        action = arrow_column(table, ACTION)[:, :6].astype(np.float64)
        task, episode = arrow_column(table, "task_index"), arrow_column(table, "episode_index")
        pairs = np.stack([episode, task], axis=1)
        _, first, group = np.unique(pairs, axis=0, return_index=True, return_inverse=True)
        group = group.reshape(-1)  # one group per (episode, label) segment, frames in order
        ends = np.cumsum(np.bincount(group))[:-1]
        segments = np.split(action[np.argsort(group, kind="stable")], ends)
        for start, rows in zip(first, segments, strict=True):
            i = int(task[start])
            reach = np.vstack([np.zeros(6), np.cumsum(rows, axis=0)])
            env = MotionEnvelope(
                tuple(int(d) for d in np.flatnonzero((rows != 0).any(axis=0))),
                tuple(reach.min(axis=0).tolist()),
                tuple(reach.max(axis=0).tolist()),
                (tuple(reach[-1].tolist()),),
            )
            label = names[i]
            out[label] = out[label].merged(env) if label in out else env
    return dict(sorted(out.items()))


def policy_features(
    meta: LeRobotDatasetMetadata, image_size: int | None
) -> tuple[dict[str, PolicyFeature], dict[str, PolicyFeature]]:
    """(input features, output features) of the policy: cameras + state in, 8-D action out."""
    feats = dataset_to_policy_features(meta.features)
    inputs = {}
    for key, ft in feats.items():
        if ft.type is FeatureType.VISUAL:
            shape = (3, image_size, image_size) if image_size else ft.shape
            inputs[key] = PolicyFeature(type=ft.type, shape=shape)
        elif key == STATE:
            inputs[key] = ft
    return inputs, {ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(ACTION_DIM,))}


def action_progress_stats(stats: dict) -> dict:
    """Dataset stats with `action` extended by the `progress` stats (same keys, concatenated)."""
    out = {k: v for k, v in stats.items() if k not in (ACTION, PROGRESS)}
    a, p = stats[ACTION], stats[PROGRESS]
    out[ACTION] = {
        k: np.concatenate(
            [
                np.asarray(a[k], dtype=np.float64).reshape(-1),
                np.asarray(p[k], dtype=np.float64).reshape(-1),
            ]
        )
        for k in a
        if k in p and k != "count"
    }
    return out


def resize_images(img: torch.Tensor, size: int | None) -> torch.Tensor:
    """(..., 3, H, W) float in [0,1] -> (..., 3, size, size); no-op when size is None or equal."""
    if size is None or img.shape[-2:] == (size, size):
        return img
    lead = img.shape[:-3]
    out = F.interpolate(
        img.reshape(-1, *img.shape[-3:]),
        size=(size, size),
        mode="bilinear",
        antialias=True,
        align_corners=False,
    )
    return out.reshape(*lead, 3, size, size)


def segment_ends(episode: np.ndarray, task: np.ndarray, progress: np.ndarray) -> np.ndarray:
    """For each row, the first row index of the next primitive segment (rows in dataset order).

    A segment starts where the episode or the label changes, or where progress restarts.
    """
    n = len(task)
    start = np.ones(n, dtype=bool)
    start[1:] = (
        (episode[1:] != episode[:-1])
        | (task[1:] != task[:-1])
        | (progress[1:] < progress[:-1] - 1e-6)
    )
    starts = np.flatnonzero(start)
    nxt = np.append(starts[1:], n)
    return np.repeat(nxt, np.diff(np.append(starts, n)))


class ProgressChunks(torch.utils.data.Dataset):
    """Frames with 8-D action chunks, all in memory: tables as arrays, videos decoded once.

    LeRobot's item reader seeks into the video for every sample, which on a CPU costs more than
    the training step itself; a small primitive dataset's frames fit in RAM as uint8, so every
    video is decoded once, sequentially, with the same timestamps LeRobot's reader would use.
    """

    def __init__(self, root: Path, chunk_size: int, image_size: int | None) -> None:
        from insight.segmentation.episodes import (
            arrow_column,
            decode_episode,
            episodes_from_table,
            task_labels,
        )

        self.meta = open_meta(root)
        ds = LeRobotDataset(repo_id=self.meta.repo_id, root=root)
        cols = ds.hf_dataset.with_format("arrow")[:]
        self._state = torch.tensor(
            arrow_column(cols, STATE), dtype=torch.float32
        )  # a copy: Arrow's is read-only
        progress = arrow_column(cols, PROGRESS).astype(np.float64).reshape(-1)
        self._action = torch.cat(
            [
                torch.tensor(arrow_column(cols, ACTION), dtype=torch.float32),
                torch.as_tensor(progress, dtype=torch.float32).reshape(-1, 1),
            ],
            dim=-1,
        )
        task_index = arrow_column(cols, "task_index")
        tasks = task_labels(ds.meta)
        self._task = [tasks[int(i)] for i in task_index]
        self._seg_end = torch.as_tensor(
            segment_ends(arrow_column(cols, "episode_index"), task_index, progress)
        )
        self._offsets = torch.arange(chunk_size)
        self.image_size = image_size
        self.camera_keys = list(self.meta.camera_keys)
        self._frames: dict[str, torch.Tensor] = {}
        episodes = episodes_from_table(ds, cols)
        for key in self.camera_keys:
            decoded = [decode_episode(ds, ep, key) for ep in episodes]
            frames = torch.from_numpy(np.concatenate(decoded)).permute(
                0, 3, 1, 2
            )  # (N, 3, H, W) uint8
            if len(frames) != len(self._task):
                raise ValueError(
                    f"{root}: {key} decodes to {len(frames)} frames, "
                    f"the tables have {len(self._task)}"
                )
            if image_size is not None and frames.shape[-2:] != (image_size, image_size):
                frames = (
                    (resize_images(frames.float() / 255.0, image_size) * 255)
                    .round()
                    .to(torch.uint8)
                )
            self._frames[key] = frames

    def __len__(self) -> int:
        return len(self._task)

    def __getitem__(self, idx: int) -> dict:
        end = int(self._seg_end[idx])
        rows = idx + self._offsets
        pad = rows >= end
        rows = rows.clamp(max=end - 1)  # padded entries repeat the segment's last action
        action = self._action[rows]  # a copy (advanced indexing)
        action[pad, PROGRESS_INDEX] = 1.0
        item = {
            STATE: self._state[idx],
            ACTION: action,
            f"{ACTION}_is_pad": pad,
            "task": self._task[idx],
        }
        for key in self.camera_keys:
            item[key] = self._frames[key][idx].float() / 255.0
        return item
