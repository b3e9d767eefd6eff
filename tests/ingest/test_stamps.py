"""Stamp fields, the duplicate-stamp policy, and error times counted from the first stream
sample."""

from __future__ import annotations

import json

import pytest
from google.protobuf.timestamp_pb2 import Timestamp

from insight.ingest import Profile, decode_file, load_profile
from insight.ingest.mcapio import Sample, stamp_ns
from tests.ingest import recordings as rec


def _profile(name: str, **changes) -> Profile:
    return Profile.model_validate({**load_profile(name).model_dump(), **changes})


def _json_sample(msg: dict) -> Sample:
    return Sample(1, 2, json.dumps(msg).encode(), json.loads)


@pytest.mark.parametrize(
    "stamp", [{"sec": 3, "nsec": 5}, {"sec": 3, "nanosec": 5}, {"seconds": 3, "nanos": 5}]
)
def test_stamp_field_pairs(stamp):
    assert stamp_ns(_json_sample({"t": stamp}), "t") == 3_000_000_005
    assert (
        stamp_ns(_json_sample({}), "log_time") == 1
        and stamp_ns(_json_sample({}), "publish_time") == 2
    )


def test_stamp_field_protobuf_and_not_a_time():
    ts = Timestamp(seconds=3, nanos=5)
    assert stamp_ns(Sample(0, 0, ts.SerializeToString(), Timestamp.FromString), "") == 3_000_000_005
    with pytest.raises(
        ValueError,
        match=r"stamp field 't' is not a time: expected integer ns or \{sec, nanosec\}"
        r" / \{seconds, nanos\} / \{sec, nsec\}, got \['sec', 'usec'\]",
    ):
        stamp_ns(_json_sample({"t": {"sec": 3, "usec": 5}}), "t")


def test_sec_nsec_camera_stamps_decode(tmp_path):
    """DROID-style JSON cameras carry {sec, nsec}: the frames are stamped from it, not the log
    time."""
    rec.write_droid(tmp_path / "d.mcap")
    streams = {
        n: {**c, "stamp": "timestamp"}
        for n, c in load_profile("droid").model_dump()["cameras"]["streams"].items()
    }
    prof = _profile("droid", cameras={"required": True, "streams": streams})
    ep = decode_file(tmp_path / "d.mcap", prof)
    assert ep.num_frames == decode_file(tmp_path / "d.mcap", load_profile("droid")).num_frames > 10


def test_duplicate_stamp_policy(tmp_path):
    rec.write_foxglove(tmp_path / "clean.mcap")
    rec.write_foxglove(tmp_path / "resent.mcap", repeat_at=13)  # the same pose message twice
    rec.write_foxglove(
        tmp_path / "clash.mcap", backwards_at=12, shift_ns=50_000_000
    )  # another pose, same stamp
    clean = decode_file(tmp_path / "clean.mcap", load_profile("foxglove"))
    with pytest.raises(
        ValueError,
        match=r"resent.mcap: /ee_pose at t=0.650s: duplicate stamp \(message 14 at "
        r"0.650s follows 0.650s\); duplicate_stamps: drop \(or dedupe\) in the profile",
    ):
        decode_file(tmp_path / "resent.mcap", load_profile("foxglove"))
    for policy in ("drop", "dedupe"):
        ep = decode_file(tmp_path / "resent.mcap", _profile("foxglove", duplicate_stamps=policy))
        assert ep.num_frames == clean.num_frames and (ep.state == clean.state).all()
    with pytest.raises(
        ValueError,
        match=r"clash.mcap: /ee_pose at t=0.550s: duplicate stamp \(message 12 .*\), "
        r"a different payload; duplicate_stamps: drop keeps the file",
    ):
        decode_file(tmp_path / "clash.mcap", _profile("foxglove", duplicate_stamps="dedupe"))
    assert (
        decode_file(
            tmp_path / "clash.mcap", _profile("foxglove", duplicate_stamps="drop")
        ).num_frames
        > 20
    )
    with pytest.raises(ValueError, match="duplicate_stamps"):
        _profile("foxglove", duplicate_stamps="keep")


def test_error_time_counts_from_the_first_stream_sample(tmp_path):
    """A latched /task message logged at time 0 does not make every error read t=0.000s."""
    rec.write_ros2(tmp_path / "nan.mcap", cameras=False, nan_frame=10, task_log_time=0)
    with pytest.raises(ValueError, match=r"nan.mcap: /ee_pose at t=0.500s: non-finite value"):
        decode_file(tmp_path / "nan.mcap", load_profile("ros2"))
