"""Broken recordings are reported with file, channel and time, skipped, and lose the batch
nothing."""

from __future__ import annotations

import numpy as np
import pytest

from insight.ingest import IngestFailed, ingest_files
from insight.robots.base import Observation
from insight.robots.recorder import DemoRecorder
from tests.ingest import recordings as rec


def _nan_pose(path, n=30, at=10):
    s = rec.trajectory(n)
    with DemoRecorder(path, task="pick", start_ns=rec.T0) as r:
        for k in range(n):
            state = s[k].astype(np.float32)
            if k == at:
                state[0] = np.nan
            r.write(
                Observation(state, {c: rec.image(k, c) for c in ("scene", "wrist")}), np.zeros(7)
            )


def _truncated(path):
    rec.write_insight(path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) * 2 // 3])


def test_bad_files_skipped_good_ones_land(tmp_path, tmp_store, load):
    rec.write_insight(tmp_path / "a_good.mcap", seed=1)
    _truncated(tmp_path / "b_truncated.mcap")
    rec.write_insight(tmp_path / "c_no_wrist.mcap", cameras=("scene",))
    _nan_pose(tmp_path / "d_nan.mcap")
    rec.write_insight(tmp_path / "e_good.mcap", seed=2)
    report = ingest_files([tmp_path], "batch", store=tmp_store)
    outcome = {f.path.rsplit("/", 1)[-1]: f for f in report.files}
    assert [outcome[n].status for n in sorted(outcome)] == [
        "decoded",
        "failed",
        "failed",
        "failed",
        "decoded",
    ]
    assert "b_truncated.mcap: truncated or corrupt MCAP" in outcome["b_truncated.mcap"].error
    assert outcome["c_no_wrist.mcap"].error.startswith(
        "c_no_wrist.mcap: /camera/wrist/compressed: "
        "missing required channel /camera/wrist/compressed"
    )
    assert outcome["d_nan.mcap"].error.startswith(
        "d_nan.mcap: /robot/state at t=0.500s: non-finite value [nan"
    )
    ds = load(tmp_store, report.ref)
    assert (
        ds.num_episodes == 2
        and len(ds) == outcome["a_good.mcap"].frames + outcome["e_good.mcap"].frames
    )
    lin = tmp_store.lineage(report.ref)
    assert sorted(s.path.rsplit("/", 1)[-1] for s in lin.sources) == ["a_good.mcap", "e_good.mcap"]
    assert {r["path"].rsplit("/", 1)[-1] for r in lin.extra["rejected"]} == {
        "b_truncated.mcap",
        "c_no_wrist.mcap",
        "d_nan.mcap",
    }


def test_backwards_stamps(tmp_path, tmp_store, load):
    rec.write_foxglove(tmp_path / "good.mcap")
    rec.write_foxglove(tmp_path / "back.mcap", backwards_at=12)
    report = ingest_files([tmp_path], "fox", store=tmp_store, profile="foxglove")
    bad = next(f for f in report.files if f.status == "failed")
    assert bad.error.startswith(
        "back.mcap: /ee_pose at t=0.480s: stamps go backwards (message 12 at 0.480s follows 0.550s)"
    )
    assert load(tmp_store, report.ref).num_episodes == 1


def test_corrupt_jpeg(tmp_path, tmp_store, load):
    rec.write_droid(tmp_path / "ok.mcap")
    rec.write_droid(tmp_path / "jpeg.mcap", corrupt_frame=9)
    report = ingest_files([tmp_path], "droid", store=tmp_store, profile="droid")
    bad = next(f for f in report.files if f.status == "failed")
    assert bad.error.startswith(
        "jpeg.mcap: /camera/exterior_1/compressed at t=0.603s: image decode failed"
    )
    assert load(tmp_store, report.ref).num_episodes == 1


def test_duplicate_stamp_and_gap(tmp_path):
    from insight.ingest import Profile, decode_file, load_profile

    rec.write_foxglove(tmp_path / "dup.mcap", backwards_at=29, shift_ns=50_000_000)
    with pytest.raises(
        ValueError, match=r"dup.mcap: /ee_pose at t=1.400s: duplicate stamp \(message 29"
    ):
        decode_file(tmp_path / "dup.mcap", load_profile("foxglove"))
    rec.write_ros2(tmp_path / "slow.mcap", cameras=False)

    def skew(s: float) -> Profile:
        spec = load_profile("ros2").model_dump()
        return Profile.model_validate({**spec, "resample": {"method": "nearest", "max_skew_s": s}})

    assert (
        decode_file(tmp_path / "slow.mcap", skew(0.05), fps=30).num_frames > 30
    )  # 20 Hz poses, 30 fps
    with pytest.raises(
        ValueError, match=r"slow.mcap: /ee_pose at t=0.0\d+s: gap: no sample within 0.01s"
    ):
        decode_file(tmp_path / "slow.mcap", skew(0.01), fps=30)


def test_strict_and_all_bad_publish_nothing(tmp_path, tmp_store):
    rec.write_insight(tmp_path / "good.mcap")
    _truncated(tmp_path / "bad.mcap")
    with pytest.raises(IngestFailed, match="--strict: 1 of 2 file"):
        ingest_files([tmp_path], "strict", store=tmp_store, strict=True)
    with pytest.raises(IngestFailed, match="no good file among 1"):
        ingest_files([tmp_path / "bad.mcap"], "strict", store=tmp_store)
    assert tmp_store.versions("strict") == []
