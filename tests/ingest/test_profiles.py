"""Each profile's layout ingests into a LeRobot dataset whose frames match the recorded motion."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from insight.ingest import episode_sources, ingest_files, read_ground_truth
from insight.robots.base import ACTION_NAMES, STATE_NAMES
from tests.ingest import recordings as rec

WRITERS = {
    "insight": rec.write_insight,
    "droid": rec.write_droid,
    "ros2": rec.write_ros2,
    "foxglove": rec.write_foxglove,
}


def _expected_actions(s: np.ndarray) -> np.ndarray:
    from insight.rotations import local_delta

    nxt = np.concatenate([s[1:], s[-1:]])
    return np.concatenate(
        [nxt[:, :3] - s[:, :3], local_delta(s[:, 3:6], nxt[:, 3:6]), nxt[:, 6:]], 1
    )


@pytest.mark.parametrize("profile", list(WRITERS))
def test_profile_ingests_into_lerobot(profile, tmp_path, tmp_store, load):
    truth = WRITERS[profile](tmp_path / f"{profile}.mcap")
    report = ingest_files([tmp_path], "demo", store=tmp_store, profile=profile)
    assert report.ref == "demo@v1" and [f.status for f in report.files] == ["decoded"]
    ds = load(tmp_store, report.ref)
    n = report.files[0].frames
    assert ds.num_episodes == 1 and len(ds) == n == 30 - 2 * rec.IDLE  # idle head/tail dropped
    assert ds.fps == (15 if profile == "droid" else 20)
    assert ds.meta.features["observation.state"]["names"] == list(STATE_NAMES)
    assert ds.meta.features["action"]["names"] == list(ACTION_NAMES)
    off = episode_sources(tmp_store, report.ref)[0]["frame_offset"]
    assert off == rec.IDLE  # the last still frame, where the motion starts from
    states = np.stack([ds[k]["observation.state"].numpy() for k in range(n)])
    actions = np.stack([ds[k]["action"].numpy() for k in range(n)])
    np.testing.assert_allclose(states, truth[off : off + n], atol=1e-5)
    np.testing.assert_allclose(actions[:-1], _expected_actions(truth)[off : off + n - 1], atol=1e-5)
    for k in (0, n - 1):
        item = ds[k]
        assert item["observation.images.scene"].shape == (3, 64, 64)
        assert item["observation.images.wrist"].shape == (3, 64, 64)
        # green encodes the recorded frame index: the video frame belongs to this state
        green = item["observation.images.scene"][1].float().mean().item() * 255
        assert abs(green - ((off + k) * 8) % 256) < 12
    assert (
        item["task"]
        == {
            "insight": "pick up the cube",
            "droid": "open the drawer",
            "ros2": "close the drawer",
            "foxglove": "flip the block",
        }[profile]
    )


def test_state_only_recording(tmp_path, tmp_store, load):
    truth = rec.write_ros2(tmp_path / "arm.mcap", cameras=False)
    report = ingest_files([tmp_path / "arm.mcap"], "arm", store=tmp_store, profile="ros2")
    ds = load(tmp_store, report.ref)
    assert not any(k.startswith("observation.images") for k in ds.meta.features)
    assert ds[0]["observation.state"].shape == (7,)
    np.testing.assert_allclose(ds[0]["observation.state"].numpy(), truth[rec.IDLE], atol=1e-5)


def test_user_profile_converts_mm(tmp_path, tmp_store, load):
    """A profile written as plain YAML (no code) declares mm; the droid preset (m) rejects the
    file."""
    truth = rec.write_droid(tmp_path / "mm.mcap", mm=True)
    with pytest.raises(
        ValueError,
        match=r"mm.mcap: /robot_state at t=0.000s: position 400 m exceeds 3.0 m"
        r".*wrong units.*units.position: mm",
    ):
        ingest_files([tmp_path / "mm.mcap"], "mm", store=tmp_store, profile="droid")
    spec = yaml.safe_load((Path(__file__).parents[2] / "configs/ingest/droid.yaml").read_text())
    spec["state"]["units"] = spec["action"]["target"]["units"] = {"position": "mm"}
    (tmp_path / "rig.yaml").write_text(yaml.safe_dump(spec))
    report = ingest_files(
        [tmp_path / "mm.mcap"], "mm", store=tmp_store, profile=tmp_path / "rig.yaml"
    )
    state = load(tmp_store, report.ref)[0]["observation.state"].numpy()
    np.testing.assert_allclose(state, truth[rec.IDLE], atol=1e-5)


def test_instruction_from_cli_and_sidecar(tmp_path, tmp_store, load):
    rec.write_ros2(tmp_path / "a.mcap", cameras=False, task="")  # empty /task message
    (tmp_path / "a.txt").write_text("stack the cups\n")
    report = ingest_files([tmp_path / "a.mcap"], "side", store=tmp_store, profile="ros2")
    assert load(tmp_store, report.ref)[0]["task"] == "stack the cups"
    assert len(tmp_store.lineage(report.ref).sources) == 2  # the sidecar is a source too
    report = ingest_files(
        [tmp_path / "a.mcap"], "side", store=tmp_store, profile="ros2", task="wipe"
    )
    assert load(tmp_store, report.ref)[0]["task"] == "wipe"


def test_lineage_and_ground_truth(tmp_path, tmp_store):
    for i in range(2):
        rec.write_insight(tmp_path / f"d{i}.mcap", seed=i)
    report = ingest_files([tmp_path], "gt", store=tmp_store)
    lin = tmp_store.lineage(report.ref)
    from insight.storage.hashing import file_sha256

    assert [(Path(s.path).name, s.sha256) for s in lin.sources] == [
        (f"d{i}.mcap", file_sha256(tmp_path / f"d{i}.mcap")) for i in range(2)
    ]
    eps = episode_sources(tmp_store, report.ref)
    assert [Path(e["source"]).name for e in eps] == ["d0.mcap", "d1.mcap"]
    segs = read_ground_truth(eps[1]["source"])
    assert segs == [
        {"label": "reach", "start_frame": 0, "end_frame": 15},
        {"label": "grasp", "start_frame": 15, "end_frame": 30},
    ]
