"""The batch writer's dataset is the one lerobot's own recording writer makes of the same
episodes."""

from __future__ import annotations

import json

import numpy as np
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from insight.ingest import ingest_files
from insight.ingest.cache import FileManifest, cache_dir
from insight.ingest.decode import decode_file
from insight.ingest.profile import load_profile
from insight.ingest.writer import ROBOT_TYPE, _files, dataset_features, image_key, write_dataset
from tests.ingest import recordings as rec


def _lerobot_reference(root, manifests: list[FileManifest], fps: int) -> LeRobotDataset:
    """The same episodes (decoded again: the cache keeps their videos, not their frames) through
    add_frame/save_episode, as a live recording writes them."""
    ds = LeRobotDataset.create(
        repo_id="insight/ref",
        fps=fps,
        features=dataset_features(manifests[0].cameras),
        root=root,
        robot_type=ROBOT_TYPE,
        use_videos=True,
    )
    for m in manifests:
        ep = decode_file(m.path, load_profile("insight"), fps=fps)
        for k in range(ep.num_frames):
            ds.add_frame(
                {
                    "observation.state": ep.state[k],
                    "action": ep.action[k],
                    "task": ep.task,
                    **{image_key(c): im[k] for c, im in ep.images.items()},
                }
            )
        ds.save_episode()
    ds.finalize()
    return LeRobotDataset("insight/ref", root=root)


def test_same_dataset_as_lerobots_writer(tmp_path, tmp_store):
    for i, (n, task) in enumerate(
        [(30, "pick up the cube"), (24, "open the drawer"), (28, "pick up the cube")]
    ):
        rec.write_insight(tmp_path / "mcap" / f"d{i}.mcap", n, task=task, seed=i)
    ingest_files([tmp_path / "mcap"], "demo", store=tmp_store)
    manifests = sorted(
        (
            FileManifest.model_validate_json(p.read_text())
            for p in cache_dir(tmp_store.root).glob("*.json")
        ),
        key=lambda m: m.path,
    )
    ref = _lerobot_reference(tmp_path / "ref", manifests, 20)
    write_dataset(tmp_path / "ours", "insight/ref", 20, manifests)
    ours = LeRobotDataset("insight/ref", root=tmp_path / "ours")

    assert not list((tmp_path / "ours").glob(".videos-*"))
    info = [
        json.loads((p / "meta/info.json").read_text())
        for p in (tmp_path / "ref", tmp_path / "ours")
    ]
    assert info[0] == info[1]
    assert ours.meta.tasks.equals(ref.meta.tasks)
    a, b = ref.meta.episodes.to_pandas(), ours.meta.episodes.to_pandas()
    assert list(a.columns) == list(b.columns)
    for col in (c for c in a.columns if not c.startswith("stats/")):
        assert [np.asarray(x).tolist() for x in a[col]] == [
            np.asarray(x).tolist() for x in b[col]
        ], col
    for key, stats in ref.meta.stats.items():
        for name, value in stats.items():
            if (
                name != "count" or "images" not in key
            ):  # lerobot counts pixels when streaming, frames here
                np.testing.assert_allclose(
                    ours.meta.stats[key][name], value, atol=2e-3, err_msg=f"{key} {name}"
                )
    assert len(ours) == len(ref) == 30 + 24 + 28 - 6 * rec.IDLE
    for k in (0, 21, 22, len(ref) - 1):  # first, last of episode 0, first of 1, last frame
        x, y = ref[k], ours[k]
        for name, v in x.items():
            assert (v == y[name]).all() if hasattr(v, "shape") else v == y[name], (k, name)


def test_file_rotation_follows_lerobots_size_rule():
    assert _files([40, 40, 40, 10, 90], 100, chunks_size=2) == [
        (0, 0),
        (0, 0),
        (0, 1),
        (0, 1),
        (1, 0),
    ]
