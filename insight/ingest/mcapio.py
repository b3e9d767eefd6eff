"""Read the channels a profile needs from an MCAP file in one linear pass.

A linear pass (not the summary index) is deliberate: it reads every record, validates chunk CRCs and
demands the footer, so a truncated or corrupt file is rejected instead of silently yielding the
messages before the damage.
"""

from __future__ import annotations

import base64
import json
import re
import struct
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from google.protobuf.message import DecodeError
from mcap.exceptions import McapError
from mcap.records import Channel, Footer, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoders
from mcap_ros2.decoder import DecoderFactory as Ros2Decoders
from zstandard import ZstdError

from insight.ingest.errors import IngestError

GROUND_TRUTH_TOPIC = "/insight/ground_truth"
#: what a damaged message (JSON, protobuf, ROS 2 CDR) or a field path that does not fit it raises
MESSAGE_ERRORS: tuple[type[Exception], ...] = (
    KeyError,
    AttributeError,
    IndexError,
    TypeError,
    ValueError,
    DecodeError,
    struct.error,
    RuntimeError,
)
#: (seconds, nanoseconds) field pairs a stamp message may carry: ROS 2, protobuf Timestamp, JSON
STAMP_FIELDS = (("sec", "nanosec"), ("seconds", "nanos"), ("sec", "nsec"))


@dataclass
class Sample:
    log_time: int
    publish_time: int
    raw: bytes
    decode: Callable[[bytes], Any]

    def message(self) -> Any:
        return self.decode(self.raw)


@dataclass
class Recording:
    path: Path
    topics: set[str] = field(default_factory=set)  # every channel in the file
    samples: dict[str, list[Sample]] = field(default_factory=dict)  # only the requested topics
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    start_ns: int | None = None  # first log time of a stream sample (error messages count from it)

    def rel_s(self, ns: int) -> float:
        return (ns - (ns if self.start_ns is None else self.start_ns)) / 1e9


def _json(data: bytes) -> Any:
    return json.loads(data)


def _identity(data: bytes) -> bytes:
    return data


def read_mcap(
    path: Path, topics: set[str], untimed: set[str] | frozenset[str] = frozenset()
) -> Recording:
    """Messages of `topics` (still encoded; decode on demand), all metadata, all channel names.

    `start_ns` is the first log time among `topics` other than `untimed` (e.g. an instruction
    topic).
    """
    rec = Recording(path=path, samples={t: [] for t in topics})
    schemas: dict[int, Schema] = {}
    channels: dict[int, tuple[Channel, Callable[[bytes], Any]]] = {}
    factories = (ProtobufDecoders(), Ros2Decoders())
    saw_footer = False
    try:
        with open(path, "rb") as f:
            for r in StreamReader(f, validate_crcs=True).records:
                if isinstance(r, Message):
                    if r.channel_id in channels:
                        ch, dec = channels[r.channel_id]
                        if ch.topic in topics:
                            rec.samples[ch.topic].append(
                                Sample(r.log_time, r.publish_time, r.data, dec)
                            )
                            if ch.topic not in untimed:
                                rec.start_ns = (
                                    r.log_time
                                    if rec.start_ns is None
                                    else min(rec.start_ns, r.log_time)
                                )
                elif isinstance(r, Schema):
                    schemas[r.id] = r
                elif isinstance(r, Channel):
                    rec.topics.add(r.topic)
                    try:
                        channels[r.id] = (r, _decoder(r, schemas.get(r.schema_id), factories))
                    except MESSAGE_ERRORS as e:
                        raise IngestError(
                            path,
                            f"cannot read the schema ({type(e).__name__}: {e})",
                            channel=r.topic,
                        ) from e
                elif isinstance(r, Metadata):
                    rec.metadata[r.name] = dict(r.metadata)
                elif isinstance(r, Footer):
                    saw_footer = True
    except OSError as e:
        raise IngestError(path, f"cannot read file: {e.strerror or e}") from e
    except (
        McapError,
        ValueError,
        EOFError,
        struct.error,
        ZstdError,
        RuntimeError,
    ) as e:  # RuntimeError: lz4
        raise IngestError(
            path, f"truncated or corrupt MCAP file ({type(e).__name__}: {e or 'no detail'})"
        ) from e
    if not saw_footer:
        raise IngestError(path, "truncated MCAP file (no footer)")
    return rec


def _decoder(ch: Channel, schema: Schema | None, factories) -> Callable[[bytes], Any]:
    if ch.message_encoding == "json":
        return _json
    for fac in factories:
        dec = fac.decoder_for(ch.message_encoding, schema)
        if dec is not None:
            return dec
    return _identity


_STEP = re.compile(r"([^.\[\]]+)|\[(-?\d*)(?::(-?\d*))?\]")


def get_field(msg: Any, path: str) -> Any:
    """Follow a dotted path with [i] / [a:b] into a dict, protobuf or ROS 2 message."""
    cur = msg
    for m in _STEP.finditer(path):
        name, start, stop = m.group(1), m.group(2), m.group(3)
        if name is not None:
            cur = cur[name] if isinstance(cur, dict) else getattr(cur, name)
        elif stop is None and ":" not in m.group(0):
            cur = list(cur)[int(start)]
        else:
            cur = list(cur)[int(start) if start else None : int(stop) if stop else None]
    return cur


def stamp_ns(sample: Sample, stamp: str, msg: Any | None = None) -> int:
    """Time of a sample per the profile: log/publish time or a stamp field in the message."""
    if stamp == "log_time":
        return sample.log_time
    if stamp == "publish_time":
        return sample.publish_time
    v = get_field(msg if msg is not None else sample.message(), stamp)
    if isinstance(v, (int, float)):
        return int(v)
    for sec, nsec in STAMP_FIELDS:
        if _has(v, sec) and _has(v, nsec):
            return int(get_field(v, sec)) * 1_000_000_000 + int(get_field(v, nsec))
    names = sorted(v) if isinstance(v, dict) else type(v).__name__
    raise ValueError(
        f"stamp field {stamp!r} is not a time: expected integer ns or "
        f"{' / '.join('{' + sec + ', ' + nsec + '}' for sec, nsec in STAMP_FIELDS)}, got {names}"
    )


def _has(v: Any, name: str) -> bool:
    return name in v if isinstance(v, dict) else hasattr(v, name)


def as_bytes(v: Any) -> bytes:
    """Image payloads: protobuf/ROS bytes, a list of ints, or base64 text (JSON)."""
    if isinstance(v, (bytes, bytearray, memoryview)):
        return bytes(v)
    if isinstance(v, str):
        return base64.b64decode(v)
    return bytes(bytearray(v))


def read_ground_truth(mcap_path: str | Path) -> list[dict]:
    """Primitive segments recorded on `/insight/ground_truth` (label, start_frame, end_frame).

    Frames are recorded frame indices; map them to dataset frames with the episode's
    `frame_offset` from `episode_sources()`. Empty when the file has no ground truth.
    """
    rec = read_mcap(Path(mcap_path), {GROUND_TRUTH_TOPIC})
    segments: list[dict] = []
    for s in rec.samples[GROUND_TRUTH_TOPIC]:
        segments.extend(dict(seg) for seg in get_field(s.message(), "segments"))
    return segments
