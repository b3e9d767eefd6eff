"""`insight sim record` writes MCAP demos that decode back to the recorded frames."""

from __future__ import annotations

import json

import cv2
import numpy as np
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from mcap.reader import make_reader
from typer.testing import CliRunner

from insight.cli.main import app
from insight.robots.recorder import GROUND_TRUTH_TOPIC, STATE_TOPIC, DemoRecorder, camera_topic
from insight.sim import make_env
from insight.sim.scripted import run_scripted


def _read(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        msgs: dict[str, list] = {}
        for schema, channel, message in reader.iter_messages():
            msgs.setdefault(channel.topic, []).append((schema, message))
    return meta, msgs


def test_round_trip_images_and_poses(tmp_path):
    env = make_env("drawer_open")
    seen = []
    path = tmp_path / "demo.mcap"
    with DemoRecorder(
        path,
        task=env.task.instruction,
        metadata={"task_name": "drawer_open", "seed": 3, "robot": "sim"},
    ) as rec:

        def on_step(obs, action):
            seen.append((obs.state.copy(), obs.images["scene"].copy()))
            rec.write(obs, action)

        r = run_scripted(env, 3, on_step=on_step)
        rec.write_ground_truth(r.segments)
    assert r.success
    meta, msgs = _read(path)
    assert meta["insight"]["task_name"] == "drawer_open" and meta["insight"]["robot"] == "sim"
    states = [json.loads(m.data) for _, m in msgs[STATE_TOPIC]]
    assert len(states) == len(seen) == r.num_frames
    for s, (state, _) in zip(states, seen, strict=True):
        np.testing.assert_allclose(
            s["ee_position"] + s["ee_rpy"] + [s["gripper"]], state, atol=1e-6
        )
    scene = msgs[camera_topic("scene")]
    assert scene[0][0].name == "foxglove.CompressedImage"
    for (_, m), (_, img) in zip(scene[::10], seen[::10], strict=False):
        msg = CompressedImage.FromString(m.data)
        dec = cv2.cvtColor(
            cv2.imdecode(np.frombuffer(msg.data, np.uint8), cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB
        )
        assert dec.shape == img.shape and np.abs(dec.astype(int) - img).mean() < 6
    stamps = [m.log_time for _, m in msgs[STATE_TOPIC]]
    assert np.all(np.diff(stamps) == 50_000_000)  # 20 Hz
    gt = json.loads(msgs[GROUND_TRUTH_TOPIC][0][1].data)["segments"]
    assert [g["label"] for g in gt] == env.task_spec().labels() and gt[-1][
        "end_frame"
    ] == r.num_frames


def test_cli_record_keeps_successes_and_reports(tmp_path):
    out = tmp_path / "demos"
    res = CliRunner().invoke(
        app,
        [
            "sim",
            "record",
            "--task",
            "drawer_open",
            "--episodes",
            "2",
            "--out",
            str(out),
            "--seed",
            "7",
            "--width",
            "32",
            "--height",
            "32",
        ],
    )
    assert res.exit_code == 0, res.output
    files = sorted(out.glob("*.mcap"))
    assert [f.name for f in files] == ["drawer_open_00007.mcap", "drawer_open_00008.mcap"]
    assert "0 failed" in res.output
    meta, msgs = _read(files[1])
    assert meta["insight"]["seed"] == "8" and meta["insight"]["task"] == "open the drawer"
    assert GROUND_TRUTH_TOPIC in msgs and camera_topic("wrist") in msgs


def test_cli_errors_are_one_line(tmp_path):
    res = CliRunner().invoke(
        app, ["sim", "play", "--task", "pick_plac", "--out", str(tmp_path / "x.gif")]
    )
    assert res.exit_code == 2 and "did you mean 'pick_place'" in res.output
    res = CliRunner().invoke(
        app, ["sim", "play", "--task", "pick_place", "--out", str(tmp_path / "x.avi")]
    )
    assert res.exit_code == 2 and "unsupported format" in res.output


def test_cli_play_writes_gif(tmp_path):
    out = tmp_path / "roll.gif"
    res = CliRunner().invoke(
        app, ["sim", "play", "--task", "drawer_close", "--out", str(out), "--size", "32"]
    )
    assert res.exit_code == 0, res.output
    assert out.stat().st_size > 1000 and "success" in res.output
