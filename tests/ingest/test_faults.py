"""Issue 20: damaged messages and sidecars fail only their file, named; a crash-broken cache entry
is decoded again; a teleporting pose is refused; a read-only store or a file as the store is a
one-line error before anything is written."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from typer.testing import CliRunner

from insight.cli.main import app
from insight.ingest import IngestFailed, ingest_files
from insight.ingest.cache import cache_dir, prune_cache
from insight.robots.base import Observation
from insight.robots.recorder import DemoRecorder
from insight.storage import StoreError
from tests.ingest import recordings as rec
from tests.reliability.faults import read_only


def test_garbage_protobuf_message_fails_only_its_file_without_prefect(tmp_path, tmp_store):
    rec.write_foxglove(tmp_path / "src.mcap")
    rec.rewrite_messages(
        tmp_path / "src.mcap",
        tmp_path / "bad.mcap",
        lambda topic, i, data: b"\xff\xff\xff\xff" if topic == "/ee_pose" and i == 7 else data,
    )
    (tmp_path / "src.mcap").rename(tmp_path / "good.mcap")
    report = ingest_files([tmp_path], "fox", store=tmp_store, profile="foxglove")
    bad = next(f for f in report.files if f.status == "failed")
    assert bad.error.startswith("bad.mcap: /ee_pose at t=0.350s: cannot read message (DecodeError")
    assert report.count("decoded") == 1 and report.ref == "fox@v1"


@pytest.mark.parametrize(
    "sidecar", ['{"language_instruction": "open', "[1, 2]", b"\xff\xfe", b"[" * 50_000]
)
def test_broken_json_sidecar_names_the_sidecar(tmp_path, tmp_store, sidecar):
    rec.write_droid(tmp_path / "a.mcap")
    rec.write_droid(tmp_path / "b.mcap", task="")  # no instruction in the file: read the sidecar
    (tmp_path / "b.json").write_bytes(sidecar if isinstance(sidecar, bytes) else sidecar.encode())
    report = ingest_files([tmp_path], "droid", store=tmp_store, profile="droid")
    bad = next(f for f in report.files if f.status == "failed")
    assert bad.error.startswith(f"b.mcap: sidecar {tmp_path / 'b.json'}: ")
    assert ("expected a JSON object" in bad.error) == (sidecar == "[1, 2]")
    assert report.count("decoded") == 1


@pytest.mark.parametrize("damage", ["empty", "truncated", "missing"])
def test_crash_broken_cache_manifest_is_decoded_again(tmp_path, tmp_store, damage):
    rec.write_insight(tmp_path / "d.mcap")
    ingest_files([tmp_path], "c", store=tmp_store)
    (meta,) = cache_dir(tmp_store.root).glob("*.json")
    if damage == "missing":
        meta.unlink()
    else:
        meta.write_text("" if damage == "empty" else meta.read_text()[:40])
    again = ingest_files([tmp_path], "c", store=tmp_store)
    assert [f.status for f in again.files] == ["decoded"] and again.ref == "c@v2"
    assert json.loads(meta.read_text())["frames"] == again.files[0].frames


def test_prune_cache_removes_what_a_crash_left(tmp_path, tmp_store):
    rec.write_insight(tmp_path / "d.mcap")
    ingest_files([tmp_path], "c", store=tmp_store)
    root = cache_dir(tmp_store.root)
    (good,) = root.glob("*.npz")
    orphan = root / "0123.npz"
    orphan.write_bytes(good.read_bytes())  # decoded, killed before its manifest
    broken = root / "4567.npz"
    broken.write_bytes(b"")
    (root / "4567.json").write_text("")
    dead = root / "89ab.999999999.tmp.npz"
    dead.write_bytes(b"partial")
    mine = root / f"cdef.{os.getpid()}.tmp.json"  # a live writer's
    mine.write_text("{")
    removed = prune_cache(tmp_store.root)
    assert sorted(p.name for p in removed) == sorted(
        [orphan.name, broken.name, "4567.json", dead.name]
    )
    assert good.is_file() and good.with_suffix(".json").is_file() and mine.is_file()
    r = CliRunner().invoke(app, ["store", "gc", "--store", str(tmp_store.root)])
    assert r.exit_code == 0 and "removed 0 item(s)" in r.output


def test_one_frame_pose_jump_is_refused(tmp_path, tmp_store):
    s = rec.trajectory(30)
    with DemoRecorder(tmp_path / "jump.mcap", task="pick", start_ns=rec.T0) as r:
        for k in range(30):
            state = s[k].astype(np.float32)
            if k == 12:
                state[0] += 2.3  # the tracker lost the marker for one sample
            r.write(
                Observation(state, {c: rec.image(k, c) for c in ("scene", "wrist")}), np.zeros(7)
            )
    rec.write_insight(tmp_path / "ok.mcap")
    report = ingest_files([tmp_path], "j", store=tmp_store)
    bad = next(f for f in report.files if f.status == "failed")
    assert bad.error.startswith("jump.mcap: /robot/state at t=0.600s: the pose jumps 2.30")


def test_store_that_is_a_file_or_read_only(tmp_path):
    rec.write_insight(tmp_path / "in" / "d.mcap")
    (tmp_path / "file").write_text("")
    runner = CliRunner()
    for args in (["store", "ls"], ["ingest", str(tmp_path / "in"), "-d", "x", "--no-prefect"]):
        r = runner.invoke(app, [*args, "--store", str(tmp_path / "file")])
        assert (
            r.exit_code == 2 and f"store root {tmp_path / 'file'} is not a directory" in r.output
        ), r.output
    ro = tmp_path / "ro"
    ro.mkdir()
    with read_only(ro) as enforced:
        if not enforced:
            pytest.skip("cannot make a directory read-only here")
        r = runner.invoke(app, ["ingest", str(tmp_path / "in"), "-d", "x", "--store", str(ro)])
        assert r.exit_code == 2 and f"store root {ro} is not writable" in r.output, r.output
        with pytest.raises(StoreError, match="not writable"):
            ingest_files([tmp_path / "in"], "x", store=ro)
        assert list(ro.iterdir()) == []  # not even the decode cache


def test_gripper_command_outside_0_1_is_refused(tmp_path, tmp_store):
    """1e308 in the action's gripper slot once became inf in the float32 dataset."""
    rec.write_insight(tmp_path / "src.mcap")
    rec.rewrite_messages(
        tmp_path / "src.mcap",
        tmp_path / "huge.mcap",
        lambda topic, i, data: (
            json.dumps({"action": [0.004, 0, -0.002, 0, 0, 0.01, 1e308]}).encode()
            if topic == "/robot/action" and i == 11
            else data
        ),
    )
    (tmp_path / "src.mcap").unlink()
    with pytest.raises(
        IngestFailed, match=r"huge.mcap: /robot/action at t=0.550s: gripper value 1e\+308 outside"
    ):
        ingest_files([tmp_path], "g", store=tmp_store)
