"""Decode one MCAP file into an aligned, validated episode (arrays in the dataset's conventions)."""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from insight.ingest.align import active_span, make_clock, resample, unique_stamps
from insight.ingest.errors import IngestError
from insight.ingest.mcapio import (
    MESSAGE_ERRORS,
    Recording,
    Sample,
    as_bytes,
    get_field,
    read_mcap,
    stamp_ns,
)
from insight.ingest.profile import (
    ANGLE_TO_RAD,
    LENGTH_TO_M,
    CameraSpec,
    CommandSpec,
    GripperSpec,
    PoseSpec,
    Profile,
)
from insight.rotations import local_delta, matrix_to_rpy, quat_to_matrix

log = logging.getLogger(__name__)
DUPLICATE_HINT = {
    "error": "; duplicate_stamps: drop (or dedupe) in the profile keeps the file",
    "dedupe": ", a different payload; duplicate_stamps: drop keeps the file",
}


@dataclass
class Episode:
    source: Path
    task: str
    fps: int
    clock_ns: np.ndarray  # (N,) source time of each frame
    frame_offset: int  # clock ticks dropped at the head (maps recorded frame f to f - offset)
    state: np.ndarray  # (N, 7) float32
    action: np.ndarray  # (N, 7) float32
    images: dict[str, np.ndarray]  # camera -> (N, H, W, 3) uint8

    @property
    def num_frames(self) -> int:
        return len(self.state)


@dataclass
class _Stream:
    topic: str
    stamps: np.ndarray  # int64 ns, strictly increasing
    values: np.ndarray  # (n, k) float64, or sample indices for images
    samples: list[Sample]


class _Decoder:
    def __init__(self, path: Path, profile: Profile, fps: int) -> None:
        self.path, self.p, self.fps = path, profile, fps
        self.rec: Recording

    def fail(self, what: str, channel: str | None = None, ns: int | None = None) -> IngestError:
        return IngestError(
            self.path, what, channel=channel, time_s=self.rec.rel_s(ns) if ns is not None else None
        )

    # ---------------------------------------------------------------- streams
    def stream(self, topic: str, stamp: str | None, extract) -> _Stream:
        samples = self.rec.samples[topic]
        if not samples:
            raise self.fail("channel has no messages", topic)
        stamps: np.ndarray = np.empty(len(samples), dtype=np.int64)
        rows = []
        for i, s in enumerate(samples):
            try:
                msg = s.message()
                stamps[i] = stamp_ns(s, stamp or self.p.stamp, msg)
                rows.append(extract(msg))
            except MESSAGE_ERRORS as e:
                raise self.fail(
                    f"cannot read message ({type(e).__name__}: {e})", topic, s.log_time
                ) from e
        kept = np.flatnonzero(
            unique_stamps(stamps, [s.raw for s in samples], self.p.duplicate_stamps)
        )
        if len(kept) < len(samples):
            log.warning(
                "%s: %s: dropped %d sample(s) with a repeated stamp (duplicate_stamps: %s)",
                self.path.name,
                topic,
                len(samples) - len(kept),
                self.p.duplicate_stamps,
            )
            stamps, samples, rows = (
                stamps[kept],
                [samples[k] for k in kept],
                [rows[k] for k in kept],
            )
        d = np.diff(stamps)
        if len(d) and (d <= 0).any():
            i = int(np.flatnonzero(d <= 0)[0]) + 1
            kind = "duplicate stamp" if d[i - 1] == 0 else "stamps go backwards"
            hint = DUPLICATE_HINT[self.p.duplicate_stamps] if d[i - 1] == 0 else ""
            raise self.fail(
                f"{kind} (message {kept[i]} at {self.rec.rel_s(int(stamps[i])):.3f}s follows "
                f"{self.rec.rel_s(int(stamps[i - 1])):.3f}s){hint}",
                topic,
                int(stamps[i]),
            )
        try:
            values = np.asarray(rows, dtype=np.float64).reshape(len(samples), -1)
        except ValueError:
            sizes = sorted({len(r) for r in rows})
            raise self.fail(f"messages carry different numbers of values {sizes}", topic) from None
        bad = ~np.isfinite(values).all(axis=1)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise self.fail(f"non-finite value {values[i].tolist()}", topic, int(stamps[i]))
        return _Stream(topic, stamps, values, samples)

    def pose(self, spec: PoseSpec) -> _Stream:
        """(n, 7): position [m], rpy [rad], gripper [0,1] (NaN when the pose has no gripper)."""

        def extract(msg: Any) -> list[float]:
            pos = [float(v) for v in _vec(get_field(msg, spec.position), ("x", "y", "z"))]
            o = get_field(msg, spec.orientation)
            rot = _vec(o, ("x", "y", "z", "w"))
            if spec.orientation_format == "quat_wxyz" and (isinstance(o, dict) or hasattr(o, "x")):
                rot = rot[3:] + rot[:3]  # named fields come out xyzw
            g = float(get_field(msg, spec.gripper)) if spec.gripper else 0.0
            return [*pos, *(float(v) for v in rot), g]

        s = self.stream(spec.topic, spec.stamp, extract)
        v = s.values
        pos = v[:, :3] * LENGTH_TO_M[spec.units.position]
        if spec.orientation_format == "rpy":
            if v.shape[1] != 7:
                raise self.fail(
                    f"orientation {spec.orientation!r} has {v.shape[1] - 4} values, "
                    "expected 3 (rpy)",
                    spec.topic,
                )
            rpy = v[:, 3:6] * ANGLE_TO_RAD[spec.units.angle]
        else:
            if v.shape[1] != 8:
                raise self.fail(f"orientation {spec.orientation!r} is not a quaternion", spec.topic)
            q = v[:, 3:7]
            norm = np.linalg.norm(q, axis=1)
            bad = np.flatnonzero(np.abs(norm - 1.0) > 0.05)
            if len(bad):
                raise self.fail(
                    f"quaternion norm {norm[bad[0]]:.3f} is not 1",
                    spec.topic,
                    int(s.stamps[bad[0]]),
                )
            rpy = matrix_to_rpy(quat_to_matrix(q, spec.orientation_format[5:]))
        self.check_units(s, pos, rpy, spec.topic)
        grip = (
            self.gripper_scale(s, v[:, -1], spec.gripper_range)
            if spec.gripper
            else np.full(len(v), np.nan)
        )
        s.values = np.concatenate([pos, rpy, grip[:, None]], axis=1)
        return s

    def check_units(self, s: _Stream, pos: np.ndarray, rpy: np.ndarray, topic: str) -> None:
        lim = self.p.limits
        for name, arr, bound, unit, hint in (
            ("position", pos, lim.position_m, "m", "units.position: mm (or cm)"),
            ("angle", rpy, lim.angle_rad, "rad", "units.angle: deg"),
        ):
            over = np.flatnonzero(np.abs(arr).max(axis=1) > bound)
            if len(over):
                i = int(over[0])
                raise self.fail(
                    f"{name} {np.abs(arr[i]).max():.4g} {unit} exceeds {bound} {unit} after unit "
                    f"conversion: wrong units? declare {hint} in the profile",
                    topic,
                    int(s.stamps[i]),
                )

    def gripper_scale(self, s: _Stream, raw: np.ndarray, rng: tuple[float, float]) -> np.ndarray:
        g = (raw - rng[0]) / (rng[1] - rng[0])
        out = np.flatnonzero((g < -0.05) | (g > 1.05))
        if len(out):
            i = int(out[0])
            raise self.fail(
                f"gripper value {raw[i]:.4g} outside the declared range {list(rng)}",
                s.topic,
                int(s.stamps[i]),
            )
        return np.clip(g, 0.0, 1.0)

    def gripper(self, spec: GripperSpec) -> _Stream:
        s = self.stream(spec.topic, spec.stamp, lambda m: [float(get_field(m, spec.field))])
        s.values = self.gripper_scale(s, s.values[:, 0], spec.range)[:, None]
        return s

    def command(self, spec: CommandSpec) -> _Stream:
        s = self.stream(
            spec.topic, spec.stamp, lambda m: [float(x) for x in get_field(m, spec.field)]
        )
        if s.values.shape[1] != 7:
            raise self.fail(f"action has {s.values.shape[1]} values, expected 7", spec.topic)
        s.values[:, :3] *= LENGTH_TO_M[spec.units.position]
        s.values[:, 3:6] *= ANGLE_TO_RAD[spec.units.angle]
        lim = self.p.limits
        big = np.flatnonzero(
            (np.abs(s.values[:, :3]).max(1) > lim.step_m)
            | (np.abs(s.values[:, 3:6]).max(1) > lim.step_rad)
        )
        if len(big):
            raise self.fail(
                f"action step {s.values[big[0], :6].round(4).tolist()} exceeds {lim.step_m} m / "
                f"{lim.step_rad} rad per step: wrong units?",
                spec.topic,
                int(s.stamps[big[0]]),
            )
        s.values[:, 6] = self.gripper_scale(
            s, s.values[:, 6], (0.0, 1.0)
        )  # the command is 0 open .. 1 closed
        return s

    def camera(self, spec: CameraSpec) -> _Stream:
        s = self.stream(spec.topic, spec.stamp, lambda m: [0.0])
        s.values = np.arange(len(s.samples))[:, None]
        return s

    # ---------------------------------------------------------------- images
    def image(self, spec: CameraSpec, sample: Sample) -> np.ndarray:
        try:
            if spec.format == "bytes":
                img = _imdecode(sample.raw)
            else:
                msg = sample.message()
                img = (
                    _imdecode(as_bytes(get_field(msg, "data")))
                    if spec.format == "compressed"
                    else _raw(msg)
                )
        except MESSAGE_ERRORS + (cv2.error,) as e:
            raise self.fail(
                f"image decode failed ({type(e).__name__}: {e})", spec.topic, sample.log_time
            ) from e
        if img is None:
            raise self.fail(
                "image decode failed (corrupt or truncated image data)", spec.topic, sample.log_time
            )
        if self.p.cameras.resize and img.shape[:2] != tuple(self.p.cameras.resize):
            h, w = self.p.cameras.resize
            img = cv2.resize(img, (w, h), interpolation=cv2.INTER_AREA)
        return img

    def images(self, spec: CameraSpec, s: _Stream, idx: np.ndarray) -> np.ndarray:
        decoded: dict[int, np.ndarray] = {}
        frames = []
        for k in idx:
            k = int(k)
            if k not in decoded:
                decoded[k] = self.image(spec, s.samples[k])
                if decoded[k].shape != next(iter(decoded.values())).shape:
                    raise self.fail(
                        f"image size changed to {decoded[k].shape} from "
                        f"{next(iter(decoded.values())).shape}",
                        spec.topic,
                        s.samples[k].log_time,
                    )
            frames.append(decoded[k])
        return np.stack(frames)

    # ---------------------------------------------------------------- episode
    def run(self, task: str | None) -> Episode:
        p = self.p
        self.rec = read_mcap(
            self.path, _topics(p), untimed={s.topic for s in p.instruction if s.topic}
        )
        missing = [t for t in _required_topics(p) if t not in self.rec.topics]
        if missing:
            raise self.fail(
                f"missing required channel {missing[0]} (file has: "
                f"{', '.join(sorted(self.rec.topics)) or 'no channels'})",
                missing[0],
            )
        streams = {"state": self.pose(p.state)}
        if p.gripper is not None and p.gripper.topic in self.rec.topics:
            streams["gripper"] = self.gripper(p.gripper)
        elif p.state.gripper is None:
            raise self.fail("no gripper source", p.gripper.topic if p.gripper else None)
        if p.action.source == "command":
            assert p.action.command is not None  # ActionSpec._has_channel
            streams["command"] = self.command(p.action.command)
        elif p.action.source == "target_pose":
            assert p.action.target is not None  # ActionSpec._has_channel
            streams["target"] = self.pose(p.action.target)
        cams = {n: c for n, c in p.cameras.streams.items() if c.topic in self.rec.topics}
        for n, c in cams.items():
            streams[f"camera:{n}"] = self.camera(c)

        clock = make_clock([s.stamps for s in streams.values()], self.fps)
        if len(clock) < p.min_frames:
            raise self.fail(
                f"streams overlap for only {len(clock)} frame(s) at {self.fps} fps "
                f"(need {p.min_frames})"
            )
        idx = {}
        for name, s in streams.items():
            idx[name], gap = resample(
                s.stamps, clock, p.resample.method, int(p.resample.max_skew_s * 1e9)
            )
            if gap >= 0:
                raise self.fail(
                    f"gap: no sample within {p.resample.max_skew_s}s of this frame "
                    f"({p.resample.method})",
                    s.topic,
                    int(clock[gap]),
                )
        state = streams["state"].values[idx["state"]]
        if "gripper" in streams:
            state[:, 6] = streams["gripper"].values[idx["gripper"], 0]
        action = self.actions(state, streams, idx)
        start, stop = active_span(state, p.idle)
        if stop - start < p.min_frames:
            raise self.fail(
                f"only {stop - start} frame(s) with motion (idle threshold: "
                f"{p.idle.position_m} m, {p.idle.angle_rad} rad)"
            )
        jump = np.linalg.norm(np.diff(state[start:stop, :3], axis=0), axis=1)
        if len(jump) and jump.max() > p.limits.step_m:
            i = int(np.argmax(jump))
            raise self.fail(
                f"the pose jumps {jump[i]:.3f} m in one frame (limits.step_m {p.limits.step_m} m): "
                "a tracking glitch or mixed units",
                p.state.topic,
                int(clock[start + i + 1]),
            )
        images = {
            n: self.images(c, streams[f"camera:{n}"], idx[f"camera:{n}"][start:stop])
            for n, c in cams.items()
        }
        return Episode(
            self.path,
            self.instruction(task),
            self.fps,
            clock[start:stop],
            start,
            state[start:stop].astype(np.float32),
            action[start:stop].astype(np.float32),
            images,
        )

    def actions(self, state: np.ndarray, streams: dict[str, _Stream], idx: dict) -> np.ndarray:
        src = self.p.action.source
        if src == "command":
            return streams["command"].values[idx["command"]]
        if src == "target_pose":
            target = streams["target"].values[idx["target"]]
            grip = np.where(np.isnan(target[:, 6]), state[:, 6], target[:, 6])
        else:  # pose_delta: where the next frame is; the last frame holds still
            target = np.concatenate([state[1:], state[-1:]])
            grip = target[:, 6]
        return np.concatenate(
            [
                target[:, :3] - state[:, :3],
                local_delta(state[:, 3:6], target[:, 3:6]),
                grip[:, None],
            ],
            axis=1,
        )

    def sidecar(self, side: Path, key: str) -> Any:
        """A sidecar's text, or for `.json` its `key` (None when absent); a broken one fails the
        file."""
        try:
            text = side.read_text(encoding="utf-8")
            if side.suffix != ".json":
                return text
            data = json.loads(text)
        except (
            OSError,
            ValueError,
            RecursionError,
        ) as e:  # unreadable, not UTF-8, not JSON, absurdly nested
            raise self.fail(
                f"sidecar {side}: cannot read it as {'JSON' if side.suffix == '.json' else 'text'} "
                f"({type(e).__name__}: {e})"
            ) from e
        if not isinstance(data, dict):
            raise self.fail(
                f"sidecar {side}: expected a JSON object with a {key!r} string, got "
                f"{type(data).__name__}"
            )
        return data.get(key)

    def instruction(self, task: str | None) -> str:
        if task:
            return task
        for src in self.p.instruction:
            text = None
            if src.metadata:
                text = self.rec.metadata.get(src.metadata, {}).get(src.key or "task")
            elif src.topic and self.rec.samples.get(src.topic):
                sample = self.rec.samples[src.topic][0]
                try:
                    text = get_field(sample.message(), src.field)
                except MESSAGE_ERRORS as e:
                    raise self.fail(
                        f"cannot read the instruction ({type(e).__name__}: {e})",
                        src.topic,
                        sample.log_time,
                    ) from e
            elif src.sidecar:
                side = self.path.with_name(src.sidecar.format(stem=self.path.stem))
                if side.is_file():
                    text = self.sidecar(side, src.key or "task")
            if isinstance(text, str) and text.strip():
                return text.strip()
        raise self.fail(
            "no task instruction found (profile instruction sources: "
            f"{[s.model_dump(exclude_defaults=True) for s in self.p.instruction]}); pass --task"
        )


def _vec(v: Any, names: tuple[str, ...]) -> list[float]:
    """A list, or a message with x/y/z(/w) fields (geometry_msgs, foxglove)."""
    if isinstance(v, dict):
        return [v[n] for n in names if n in v]
    if hasattr(v, "x"):
        return [getattr(v, n) for n in names if hasattr(v, n)]
    return list(v)


def _imdecode(data: bytes) -> np.ndarray | None:
    """RGB straight from the decoder (no BGR copy to convert)."""
    return cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR_RGB)


def _raw(msg: Any) -> np.ndarray:
    """sensor_msgs/Image or foxglove RawImage with rgb8 / bgr8 / mono8 data."""
    h, w, enc, step = int(msg.height), int(msg.width), str(msg.encoding), int(msg.step)
    ch = {"rgb8": 3, "bgr8": 3, "mono8": 1}.get(enc)
    if ch is None:
        raise ValueError(f"unsupported raw image encoding {enc!r} (rgb8, bgr8, mono8)")
    buf = np.frombuffer(as_bytes(msg.data), np.uint8)
    if buf.size < h * step:
        raise ValueError(f"raw image has {buf.size} bytes, expected {h * step}")
    img = buf[: h * step].reshape(h, step)[:, : w * ch].reshape(h, w, ch)
    if enc == "mono8":
        return np.repeat(img, 3, axis=2)
    return img[..., ::-1].copy() if enc == "bgr8" else img.copy()


def _required_topics(p: Profile) -> list[str]:
    topics = [p.state.topic]
    if p.state.gripper is None and p.gripper is not None:
        topics.append(p.gripper.topic)
    if p.action.command is not None and p.action.source == "command":
        topics.append(p.action.command.topic)
    if p.action.target is not None and p.action.source == "target_pose":
        topics.append(p.action.target.topic)
    if p.cameras.required:
        topics += [c.topic for c in p.cameras.streams.values()]
    return topics


def _topics(p: Profile) -> set[str]:
    extra = [p.gripper.topic] if p.gripper else []
    extra += [c.topic for c in p.cameras.streams.values()]
    extra += [s.topic for s in p.instruction if s.topic]
    return set(_required_topics(p)) | set(extra)


def decode_file(
    path: str | Path, profile: Profile, *, fps: int | None = None, task: str | None = None
) -> Episode:
    """Read, validate, align and trim one recording; raises IngestError naming what is wrong."""
    return _Decoder(Path(path), profile, fps or profile.fps).run(task)
