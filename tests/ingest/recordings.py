"""Write real MCAP recordings in each ingest profile's layout, with a known synthetic motion."""

from __future__ import annotations

import base64
import json
from pathlib import Path

import cv2
import numpy as np
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from google.protobuf.timestamp_pb2 import Timestamp
from mcap.writer import Writer
from mcap_protobuf.writer import Writer as ProtobufWriter
from mcap_ros2.writer import Writer as Ros2Writer

from insight.robots.base import Observation
from insight.robots.recorder import DemoRecorder, GroundTruthSegment
from insight.rotations import local_delta, rpy_to_matrix

T0 = 1_700_000_000_000_000_000
HW = (64, 64)
IDLE = 4  # still frames at the head and the tail of every trajectory


def trajectory(n: int = 30, seed: int = 0) -> np.ndarray:
    """(n, 7) states: still for IDLE frames, then moving, then still again."""
    rng = np.random.default_rng(seed)
    s = np.zeros((n, 7))
    s[:, :3] = [0.4, 0.0, 0.3]
    moving = np.arange(n - 2 * IDLE)  # 0 at frame IDLE: the motion starts from there
    s[IDLE : n - IDLE, 0] += 0.004 * moving
    s[IDLE : n - IDLE, 1] += rng.uniform(-0.002, 0.002) * moving  # a per-seed sideways drift
    s[IDLE : n - IDLE, 2] -= 0.002 * moving
    s[IDLE : n - IDLE, 5] += 0.01 * moving
    s[n - IDLE :] = s[n - IDLE - 1]
    s[:, 3] = np.pi  # gripper pointing down
    s[n // 2 :, 6] = 1.0
    return s


def image(k: int, cam: str) -> np.ndarray:
    img = np.zeros((*HW, 3), np.uint8)
    img[..., 0] = (np.arange(HW[1]) * 4)[None, :]
    img[..., 1] = (k * 8) % 256
    img[..., 2] = 200 if cam == "scene" else 50
    return img


def jpeg(img: np.ndarray) -> bytes:
    return cv2.imencode(".jpg", cv2.cvtColor(img, cv2.COLOR_RGB2BGR))[1].tobytes()


def write_insight(
    path: Path,
    n: int = 30,
    *,
    task: str = "pick up the cube",
    cameras=("scene", "wrist"),
    seed: int = 0,
) -> np.ndarray:
    s = trajectory(n, seed)
    with DemoRecorder(path, task=task, start_ns=T0, metadata={"task_name": "pick"}) as rec:
        for k in range(n):
            nxt = s[min(k + 1, n - 1)]
            action = np.r_[
                nxt[:3] - s[k, :3], local_delta(s[k : k + 1, 3:6], nxt[None, 3:6])[0], nxt[6]
            ]
            rec.write(
                Observation(s[k].astype(np.float32), {c: image(k, c) for c in cameras}), action
            )
        rec.write_ground_truth(
            [GroundTruthSegment("reach", 0, n // 2), GroundTruthSegment("grasp", n // 2, n)]
        )
    return s


def _json_channel(w: Writer, topic: str) -> int:
    sid = w.register_schema(name=topic.strip("/"), encoding="jsonschema", data=b"{}")
    return w.register_channel(topic, "json", sid)


def write_droid(
    path: Path,
    n: int = 30,
    *,
    mm: bool = False,
    task: str = "open the drawer",
    fps: float = 15.0,
    corrupt_frame: int | None = None,
) -> np.ndarray:
    """JSON /robot_state and /action (absolute target pose), JSON CompressedImage (base64 JPEG)."""
    s = trajectory(n)
    dt = int(1e9 / fps)
    scale = 1000.0 if mm else 1.0
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        st, ac = _json_channel(w, "/robot_state"), _json_channel(w, "/action")
        cams = {c: _json_channel(w, f"/camera/{c}/compressed") for c in ("exterior_1", "wrist")}
        w.add_metadata("droid", {"language_instruction": task})
        for k in range(n):
            t = T0 + k * dt
            nxt = s[min(k + 1, n - 1)]
            pose = [*(s[k, :3] * scale), *s[k, 3:6]]
            w.add_message(
                st,
                t,
                json.dumps({"cartesian_position": pose, "gripper_position": s[k, 6]}).encode(),
                t,
            )
            w.add_message(
                ac,
                t,
                json.dumps(
                    {
                        "cartesian_position": [*(nxt[:3] * scale), *nxt[3:6]],
                        "gripper_position": nxt[6],
                    }
                ).encode(),
                t,
            )
            for c, ch in cams.items():
                data = jpeg(image(k, "scene" if c == "exterior_1" else "wrist"))
                if k == corrupt_frame:
                    data = data[:20] + b"\x00" * 40  # header survives, entropy data does not
                msg = {
                    "timestamp": {"sec": t // 10**9, "nsec": t % 10**9},
                    "frame_id": c,
                    "format": "jpeg",
                    "data": base64.b64encode(data).decode(),
                }
                w.add_message(ch, t + 3_000_000, json.dumps(msg).encode(), t)  # cameras lag 3 ms
        w.finish()
    return s


POSE_STAMPED = """std_msgs/Header header
geometry_msgs/Pose pose
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
================================================================================
MSG: geometry_msgs/Pose
geometry_msgs/Point position
geometry_msgs/Quaternion orientation
================================================================================
MSG: geometry_msgs/Point
float64 x
float64 y
float64 z
================================================================================
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w"""

_HEADER = """std_msgs/Header header
"""
_HEADER_DEFS = """================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec"""

JOINT_STATE = (
    _HEADER
    + """string[] name
float64[] position
float64[] velocity
float64[] effort
"""
    + _HEADER_DEFS
)
COMPRESSED_IMAGE = _HEADER + "string format\nuint8[] data\n" + _HEADER_DEFS
RAW_IMAGE = (
    _HEADER
    + """uint32 height
uint32 width
string encoding
uint8 is_bigendian
uint32 step
uint8[] data
"""
    + _HEADER_DEFS
)
STRING = "string data"


def rpy_to_quat(rpy: np.ndarray) -> np.ndarray:
    """(3,) -> xyzw via the rotation matrix (Shepperd would be overkill for test poses)."""
    m = rpy_to_matrix(rpy[None])[0]
    w = np.sqrt(max(1e-12, 1 + m[0, 0] + m[1, 1] + m[2, 2])) / 2
    if w > 1e-3:
        return np.array(
            [
                (m[2, 1] - m[1, 2]) / (4 * w),
                (m[0, 2] - m[2, 0]) / (4 * w),
                (m[1, 0] - m[0, 1]) / (4 * w),
                w,
            ]
        )
    x = np.sqrt(max(1e-12, 1 + m[0, 0] - m[1, 1] - m[2, 2])) / 2
    return np.array(
        [
            x,
            (m[0, 1] + m[1, 0]) / (4 * x),
            (m[0, 2] + m[2, 0]) / (4 * x),
            (m[2, 1] - m[1, 2]) / (4 * x),
        ]
    )


def write_ros2(
    path: Path,
    n: int = 30,
    *,
    cameras: bool = True,
    task: str = "close the drawer",
    nan_frame: int | None = None,
    task_log_time: int = T0,
) -> np.ndarray:
    """CDR PoseStamped at 20 Hz, JointState at 50 Hz, CompressedImage + raw Image at 20 Hz."""
    s = trajectory(n)
    with open(path, "wb") as f:
        w = Ros2Writer(f)
        pose_s = w.register_msgdef("geometry_msgs/PoseStamped", POSE_STAMPED)
        js = w.register_msgdef("sensor_msgs/JointState", JOINT_STATE)
        ci = w.register_msgdef("sensor_msgs/CompressedImage", COMPRESSED_IMAGE)
        ri = w.register_msgdef("sensor_msgs/Image", RAW_IMAGE)
        txt = w.register_msgdef("std_msgs/String", STRING)
        w.write_message("/task", txt, {"data": task}, log_time=task_log_time)
        hdr = lambda t: {"stamp": {"sec": t // 10**9, "nanosec": t % 10**9}, "frame_id": "base"}  # noqa: E731
        for k in range(n):
            t = T0 + k * 50_000_000
            q = rpy_to_quat(s[k, 3:6])
            pos = s[k, :3].copy()
            if k == nan_frame:
                pos[1] = float("nan")
            w.write_message(
                "/ee_pose",
                pose_s,
                {
                    "header": hdr(t),
                    "pose": {
                        "position": dict(zip("xyz", pos.tolist(), strict=True)),
                        "orientation": dict(zip("xyzw", q.tolist(), strict=True)),
                    },
                },
                log_time=t + 1_000_000,
            )
            if cameras:
                w.write_message(
                    "/camera/scene/image_raw/compressed",
                    ci,
                    {"header": hdr(t), "format": "jpeg", "data": jpeg(image(k, "scene"))},
                    log_time=t,
                )
                w.write_message(
                    "/camera/wrist/image_raw",
                    ri,
                    {
                        "header": hdr(t),
                        "height": HW[0],
                        "width": HW[1],
                        "encoding": "rgb8",
                        "is_bigendian": 0,
                        "step": HW[1] * 3,
                        "data": image(k, "wrist").tobytes(),
                    },
                    log_time=t,
                )
        for j in range(int(n * 50 / 20)):  # the gripper publishes at 50 Hz
            t = T0 + j * 20_000_000
            g = s[min(int(round(j * 20 / 50)), n - 1), 6]
            w.write_message(
                "/gripper/joint_states",
                js,
                {
                    "header": hdr(t),
                    "name": ["finger"],
                    "position": [0.08 * (1 - g)],
                    "velocity": [0.0],
                    "effort": [0.0],
                },
                log_time=t,
            )
        w.finish()
    return s


def write_foxglove(
    path: Path,
    n: int = 30,
    *,
    task: str = "flip the block",
    backwards_at: int | None = None,
    shift_ns: int = 120_000_000,
    repeat_at: int | None = None,
) -> np.ndarray:
    """protobuf PoseInFrame + CompressedImage, JSON gripper; `repeat_at`: that pose is sent
    twice."""
    s = trajectory(n)
    with open(path, "wb") as f:
        w = ProtobufWriter(f)
        raw = w._writer  # the underlying mcap writer, for the JSON gripper channel and metadata
        g = _json_channel(raw, "/gripper")
        raw.add_metadata("task", {"instruction": task})
        for k in range(n):
            t = T0 + k * 50_000_000
            if backwards_at is not None and k >= backwards_at:
                t -= shift_ns
            ts = Timestamp(seconds=t // 10**9, nanos=t % 10**9)
            q = rpy_to_quat(s[k, 3:6])
            pose = PoseInFrame(timestamp=ts, frame_id="base")
            pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = s[k, :3].tolist()
            (
                pose.pose.orientation.x,
                pose.pose.orientation.y,
                pose.pose.orientation.z,
                pose.pose.orientation.w,
            ) = q.tolist()
            for _ in range(2 if k == repeat_at else 1):
                w.write_message("/ee_pose", pose, log_time=t, publish_time=t)
            raw.add_message(g, t, json.dumps({"position": s[k, 6]}).encode(), t)
            for c in ("scene", "wrist"):
                w.write_message(
                    f"/camera/{c}",
                    CompressedImage(
                        timestamp=ts, frame_id=c, format="jpeg", data=jpeg(image(k, c))
                    ),
                    log_time=t,
                    publish_time=t,
                )
        w.finish()
    return s


def rewrite_messages(src: Path, dst: Path, change) -> None:
    """Copy an MCAP file record for record, with each message's bytes replaced by
    `change(topic, index_in_topic, data)` (return `data` to keep it)."""
    from mcap.reader import make_reader

    counts: dict[str, int] = {}
    with open(src, "rb") as f, open(dst, "wb") as out:
        reader = make_reader(f)
        w = Writer(out)
        w.start(profile=reader.get_header().profile, library="tests")
        schemas: dict[int, int] = {}
        channels: dict[int, int] = {}
        for schema, channel, msg in reader.iter_messages(log_time_order=False):
            if schema is not None and schema.id not in schemas:
                schemas[schema.id] = w.register_schema(schema.name, schema.encoding, schema.data)
            if channel.id not in channels:
                channels[channel.id] = w.register_channel(
                    channel.topic, channel.message_encoding, schemas.get(channel.schema_id, 0)
                )
            i = counts.get(channel.topic, 0)
            counts[channel.topic] = i + 1
            w.add_message(
                channels[channel.id],
                msg.log_time,
                change(channel.topic, i, msg.data),
                msg.publish_time,
                msg.sequence,
            )
        for md in reader.iter_metadata():
            w.add_metadata(md.name, dict(md.metadata))
        w.finish()
