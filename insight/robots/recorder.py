"""Write a demonstration as MCAP the way a teleop rig would (the project's own layout).

Channels (the `insight` ingest profile reads exactly these):

- ``/robot/state``   JSON  {"ee_position": [x,y,z] m, "ee_rpy": [r,p,y] rad, "gripper": g}
- ``/robot/action``  JSON  {"action": [dx,dy,dz,drx,dry,drz,gripper_cmd]}  (see robots.base)
- ``/camera/<name>/compressed``  foxglove.CompressedImage (protobuf, JPEG)
- ``/insight/ground_truth``  JSON, one message at the end: primitive segments for scoring
  segmentation only; ingest ignores it unless asked.

The task instruction and recording facts go in an MCAP metadata record named ``insight``.
Log time is the time the recorder saw the message; publish time is the sample's own stamp.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from google.protobuf.timestamp_pb2 import Timestamp
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import register_schema

from insight.robots.base import Observation

STATE_TOPIC = "/robot/state"
ACTION_TOPIC = "/robot/action"
GROUND_TRUTH_TOPIC = "/insight/ground_truth"
METADATA_NAME = "insight"


def camera_topic(name: str) -> str:
    return f"/camera/{name}/compressed"


_STATE_SCHEMA = {
    "type": "object",
    "properties": {
        "ee_position": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
        "ee_rpy": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
        "gripper": {"type": "number"},
    },
    "required": ["ee_position", "ee_rpy", "gripper"],
}
_ACTION_SCHEMA = {
    "type": "object",
    "properties": {
        "action": {"type": "array", "items": {"type": "number"}, "minItems": 7, "maxItems": 7}
    },
    "required": ["action"],
}
_GT_SCHEMA = {
    "type": "object",
    "properties": {
        "segments": {
            "type": "array",
            "items": {
                "type": "object",
                "properties": {
                    "label": {"type": "string"},
                    "start_frame": {"type": "integer"},
                    "end_frame": {"type": "integer"},
                },
            },
        }
    },
}


@dataclass(frozen=True)
class GroundTruthSegment:
    label: str
    start_frame: int  # inclusive, index of the recorded frame
    end_frame: int  # exclusive


class DemoRecorder:
    """Context manager: `write(obs, action)` once per control step, then `close()`."""

    def __init__(
        self,
        path: str | Path,
        *,
        task: str,
        metadata: dict[str, str] | None = None,
        jpeg_quality: int = 90,
        start_ns: int | None = None,
        control_hz: float = 20.0,
    ) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._f = open(self.path, "wb")
        self._w = Writer(self._f, compression=CompressionType.ZSTD)
        self._w.start(profile="", library="insight-recorder")
        self._jpeg_quality = jpeg_quality
        self._t0 = start_ns if start_ns is not None else time.time_ns()
        self._dt_ns = int(1e9 / control_hz)
        self._frame = 0
        self._channels: dict[str, int] = {}
        json_ids = {
            STATE_TOPIC: _STATE_SCHEMA,
            ACTION_TOPIC: _ACTION_SCHEMA,
            GROUND_TRUTH_TOPIC: _GT_SCHEMA,
        }
        for topic, schema in json_ids.items():
            sid = self._w.register_schema(
                name=topic.strip("/").replace("/", "."),
                encoding=SchemaEncoding.JSONSchema,
                data=json.dumps(schema).encode(),
            )
            self._channels[topic] = self._w.register_channel(topic, MessageEncoding.JSON, sid)
        self._img_schema = register_schema(self._w, CompressedImage)
        meta = {"task": task, "control_hz": str(control_hz), **(metadata or {})}
        self._w.add_metadata(METADATA_NAME, {k: str(v) for k, v in meta.items()})

    @property
    def num_frames(self) -> int:
        return self._frame

    def _channel(self, topic: str) -> int:
        if topic not in self._channels:
            self._channels[topic] = self._w.register_channel(
                topic, MessageEncoding.Protobuf, self._img_schema
            )
        return self._channels[topic]

    def write(self, obs: Observation, action: np.ndarray) -> None:
        """Record one control step: the observation seen and the action commanded after it."""
        stamp = self._t0 + self._frame * self._dt_ns
        s = obs.state
        self._json(
            STATE_TOPIC,
            {"ee_position": s[:3].tolist(), "ee_rpy": s[3:6].tolist(), "gripper": float(s[6])},
            stamp,
        )
        self._json(ACTION_TOPIC, {"action": np.asarray(action, dtype=float).tolist()}, stamp)
        for name, img in obs.images.items():
            ok, buf = cv2.imencode(
                ".jpg",
                cv2.cvtColor(img, cv2.COLOR_RGB2BGR),
                [cv2.IMWRITE_JPEG_QUALITY, self._jpeg_quality],
            )
            if not ok:
                raise RuntimeError(f"JPEG encoding failed for camera {name}")
            msg = CompressedImage(
                timestamp=Timestamp(seconds=stamp // 10**9, nanos=stamp % 10**9),
                frame_id=name,
                data=buf.tobytes(),
                format="jpeg",
            )
            self._w.add_message(
                self._channel(camera_topic(name)),
                log_time=stamp,
                data=msg.SerializeToString(),
                publish_time=stamp,
                sequence=self._frame,
            )
        self._frame += 1

    def write_ground_truth(self, segments: list[GroundTruthSegment]) -> None:
        stamp = self._t0 + self._frame * self._dt_ns
        self._json(GROUND_TRUTH_TOPIC, {"segments": [s.__dict__ for s in segments]}, stamp)

    def _json(self, topic: str, payload: dict, stamp: int) -> None:
        self._w.add_message(
            self._channels[topic],
            log_time=stamp,
            publish_time=stamp,
            data=json.dumps(payload).encode(),
            sequence=self._frame,
        )

    def close(self) -> None:
        if self._f.closed:
            return
        self._w.finish()
        self._f.close()

    def __enter__(self) -> DemoRecorder:
        return self

    def __exit__(self, exc_type, *_) -> None:
        self.close()
        if exc_type is not None:  # never leave a half demo that looks complete
            self.path.unlink(missing_ok=True)
