"""Write a rollout as MP4 (OpenCV), GIF (Pillow) or a rerun recording (.rrd)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from insight.robots.base import CAMERAS


def _tile(images: dict[str, np.ndarray], label: str) -> np.ndarray:
    order = [c for c in CAMERAS if c in images]  # scene | wrist
    frame = np.concatenate([images[k] for k in order], axis=1)
    frame = np.ascontiguousarray(frame)
    cv2.putText(
        frame,
        label,
        (3, frame.shape[0] - 5),
        cv2.FONT_HERSHEY_SIMPLEX,
        0.35,
        (255, 255, 255),
        1,
        cv2.LINE_AA,
    )
    return frame


def write_rollout(path: Path, frames: list, labels: list[str], fps: float, name: str) -> None:
    """`frames` holds (state, images, action) per control step; `labels` the primitive per step."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".rrd":
        _rerun(path, frames, labels, fps, name)
        return
    tiles = [_tile(imgs, lab) for (_, imgs, _), lab in zip(frames, labels, strict=False)]
    if path.suffix == ".gif":
        from PIL import Image

        pics = [Image.fromarray(t) for t in tiles]
        pics[0].save(path, save_all=True, append_images=pics[1:], duration=int(1000 / fps), loop=0)
        return
    h, w = tiles[0].shape[:2]
    fourcc = cv2.VideoWriter_fourcc(*"mp4v")  # type: ignore[attr-defined]  # missing from cv2's stubs
    writer = cv2.VideoWriter(str(path), fourcc, fps, (w, h))
    if not writer.isOpened():
        raise RuntimeError(f"OpenCV cannot write {path}")
    for t in tiles:
        writer.write(cv2.cvtColor(t, cv2.COLOR_RGB2BGR))
    writer.release()


def _rerun(path: Path, frames: list, labels: list[str], fps: float, name: str) -> None:
    import rerun as rr

    rr.init(f"insight_sim_{name}", spawn=False)
    rr.save(str(path))
    for i, ((state, images, action), label) in enumerate(zip(frames, labels, strict=False)):
        rr.set_time("step", sequence=i)
        rr.set_time("time", duration=i / fps)
        for cam, img in images.items():
            rr.log(f"camera/{cam}", rr.Image(img))
        rr.log("robot/ee", rr.Points3D([state[:3]], radii=0.01))
        for j, v in enumerate(state):
            rr.log(f"state/{j}", rr.Scalars(float(v)))
        for j, v in enumerate(action):
            rr.log(f"action/{j}", rr.Scalars(float(v)))
        rr.log("primitive", rr.TextLog(label))
    rr.disconnect()
