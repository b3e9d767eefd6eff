"""Cameras for real robots: OpenCV (device index or URL) and, when installed, Intel RealSense.

Every frame is RGB uint8 and time-stamped right after capture. Opening a camera reads one frame,
so a missing or dead camera fails here, before the arm is asked to move.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Literal, Protocol

import cv2
import numpy as np
from pydantic import BaseModel, ConfigDict

from insight.errors import RobotFault


class CameraError(RobotFault):
    """A camera could not be opened or stopped delivering frames."""


class CameraConfig(BaseModel):
    """One camera. `source`: OpenCV device index or URL/path; RealSense: serial number or None."""

    model_config = ConfigDict(extra="forbid")

    source: int | str | None = 0
    kind: Literal["opencv", "realsense"] = "opencv"
    width: int | None = None  # frames are resized to width x height when both are set
    height: int | None = None
    fps: int = 30


@dataclass(frozen=True)
class Frame:
    image: np.ndarray  # HxWx3 uint8 RGB
    time_s: float  # clock reading taken right after capture


class Camera(Protocol):
    name: str

    def read(self) -> Frame: ...

    def close(self) -> None: ...


#: builds a capture object from an OpenCV source; `cv2.VideoCapture` on hardware, a fake in tests
CaptureFactory = Callable[[int | str | None], Any]


def _fit(image: np.ndarray, cfg: CameraConfig) -> np.ndarray:
    if cfg.width and cfg.height and image.shape[:2] != (cfg.height, cfg.width):
        image = cv2.resize(image, (cfg.width, cfg.height), interpolation=cv2.INTER_AREA)
    return np.ascontiguousarray(image, dtype=np.uint8)


class OpenCVCamera:
    """`cv2.VideoCapture` with a one-frame buffer so reads are fresh, not queued."""

    def __init__(
        self,
        name: str,
        cfg: CameraConfig,
        *,
        # cv2.VideoCapture is overloaded for an int and a str source, not for their union
        factory: CaptureFactory = cv2.VideoCapture,  # type: ignore[assignment]
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.name, self._cfg, self._clock = name, cfg, clock
        self._cap = factory(cfg.source)
        if not self._cap.isOpened():
            self._cap.release()
            raise CameraError(f"camera {name!r}: cannot open OpenCV source {cfg.source!r}")
        self._cap.set(cv2.CAP_PROP_BUFFERSIZE, 1)
        if cfg.width and cfg.height:
            self._cap.set(cv2.CAP_PROP_FRAME_WIDTH, cfg.width)
            self._cap.set(cv2.CAP_PROP_FRAME_HEIGHT, cfg.height)
        try:
            self.read()
        except CameraError:
            self.close()
            raise

    def read(self) -> Frame:
        ok, bgr = self._cap.read()
        stamp = self._clock()
        if not ok or bgr is None:
            raise CameraError(f"camera {self.name!r}: no frame from source {self._cfg.source!r}")
        return Frame(_fit(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), self._cfg), stamp)

    def close(self) -> None:
        self._cap.release()


class RealSenseCamera:
    """Colour stream of an Intel RealSense (needs the optional `pyrealsense2` package)."""

    def __init__(
        self, name: str, cfg: CameraConfig, *, clock: Callable[[], float] = time.monotonic
    ) -> None:
        try:
            import pyrealsense2 as rs
        except ImportError:
            raise CameraError(
                f"camera {name!r}: kind 'realsense' needs pyrealsense2 "
                "(pip install pyrealsense2) or use kind 'opencv'"
            ) from None
        self.name, self._cfg, self._clock = name, cfg, clock
        rs_cfg = rs.config()
        if cfg.source is not None:
            rs_cfg.enable_device(str(cfg.source))
        rs_cfg.enable_stream(
            rs.stream.color, cfg.width or 640, cfg.height or 480, rs.format.rgb8, cfg.fps
        )
        self._pipe = rs.pipeline()
        try:
            self._pipe.start(rs_cfg)
        except RuntimeError as e:
            raise CameraError(
                f"camera {name!r}: cannot start RealSense {cfg.source!r}: {e}"
            ) from None
        self.read()

    def read(self) -> Frame:
        try:
            frames = self._pipe.wait_for_frames(1000)
        except RuntimeError as e:
            raise CameraError(f"camera {self.name!r}: no RealSense frame: {e}") from None
        stamp = self._clock()
        return Frame(_fit(np.asanyarray(frames.get_color_frame().get_data()), self._cfg), stamp)

    def close(self) -> None:
        self._pipe.stop()


def open_cameras(
    configs: Mapping[str, CameraConfig],
    *,
    # cv2.VideoCapture is overloaded for an int and a str source, not for their union
    factory: CaptureFactory = cv2.VideoCapture,  # type: ignore[assignment]
    clock: Callable[[], float] = time.monotonic,
) -> dict[str, Camera]:
    """Open every camera or none: on the first failure the ones already open are closed."""
    opened: dict[str, Camera] = {}
    try:
        for name, cfg in configs.items():
            if cfg.kind == "realsense":
                opened[name] = RealSenseCamera(name, cfg, clock=clock)
            else:
                opened[name] = OpenCVCamera(name, cfg, factory=factory, clock=clock)
    except BaseException:
        for cam in opened.values():
            cam.close()
        raise
    return opened
