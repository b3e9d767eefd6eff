"""Output dataset: one episode per segment, sync of sliced video with tables, progress, stats."""

import numpy as np
import pytest

from insight.segmentation import read_provenance, segment_dataset
from insight.segmentation.writer import PROVENANCE_FILE
from tests.segmentation.conftest import demos
from tests.segmentation.factory import INSTRUCTION, publish_demos, read_barcode


@pytest.fixture(scope="module")
def segmented(tmp_path_factory):
    from insight.storage import open_store
    from insight.vlm import load_vlm_preset, make_vlm
    from tests.segmentation.factory import pick_place_spec

    store = open_store(tmp_path_factory.mktemp("store"))
    spec = pick_place_spec()
    vlm = make_vlm(load_vlm_preset("sim"), task_lookup=lambda _: spec)
    src_demos = demos(2, seed=11, pause=True)
    src = publish_demos(store, "demos", src_demos)
    out = segment_dataset(store, src, "prims", vlm=vlm, keep_whole=True)
    return store, src, out, src_demos


def test_one_episode_per_segment_with_provenance_and_lineage(segmented):
    store, src, out, src_demos = segmented
    rec = store.lineage(out)
    assert rec.parents == [src] and rec.stage == "segment"
    prov = read_provenance(store.path(out))
    ds = store.open_dataset(out)
    segs = [p for p in prov if p.kind == "segment"]
    assert len(segs) == sum(len(d.truth) for d in src_demos)
    assert len([p for p in prov if p.kind == "whole"]) == 2
    assert ds.num_episodes == len(prov) and rec.extra["provenance"] == PROVENANCE_FILE
    tasks = set(ds.meta.tasks.index)
    assert tasks == {lab for d in src_demos for lab, _, _ in d.truth} | {INSTRUCTION}
    for ep in (0, 1):  # segments tile each source episode
        mine = [p for p in segs if p.source_episode == ep]
        assert mine[0].start_frame == 0 and mine[-1].end_frame == len(src_demos[ep].state)
        assert all(a.end_frame == b.start_frame for a, b in zip(mine, mine[1:], strict=False))
    assert rec.extra["vlm_calls"] == {"plan": 1, "per_demo": 0}


def test_sliced_video_frames_stay_in_sync_with_tables(segmented):
    from insight.segmentation.episodes import decode_episode, read_episodes

    store, src, out, src_demos = segmented
    ds = store.open_dataset(out)
    src_ds = store.open_dataset(src)
    episodes = read_episodes(ds)
    for p in read_provenance(store.path(out)):
        ep = episodes[p.episode_index]
        demo = src_demos[p.source_episode]
        t = np.arange(p.start_frame, p.end_frame)
        assert len(ep) == len(t)
        np.testing.assert_array_equal(ep.action, demo.action[t])  # actions unchanged
        np.testing.assert_array_equal(ep.state, demo.state[t])
        scene = decode_episode(ds, ep, "observation.images.scene")
        wrist = decode_episode(ds, ep, "observation.images.wrist")
        assert [read_barcode(f) for f in scene] == list(t % 256)
        assert [read_barcode(f) for f in wrist] == list((t + 100) % 256)
        # the training reader's item k is source item start+k, in every camera
        first = int(ds.meta.episodes[p.episode_index]["dataset_from_index"])
        src_first = int(src_ds.meta.episodes[p.source_episode]["dataset_from_index"])
        for k in (0, len(t) - 1):
            item, ref = ds[first + k], src_ds[src_first + p.start_frame + k]
            assert item["task"] == p.label
            for cam in ("observation.images.scene", "observation.images.wrist"):
                assert read_barcode(item[cam].numpy()) == read_barcode(ref[cam].numpy())
                assert np.abs(item[cam].numpy() - ref[cam].numpy()).mean() < 0.05


def test_progress_is_normalized_time_within_each_episode(segmented):
    store, _, out, _ = segmented
    ds = store.open_dataset(out)
    table = ds.hf_dataset.with_format("numpy")[:]
    prog = np.asarray(table["progress"]).reshape(-1)
    ep_col = np.asarray(table["episode_index"])
    assert prog.min() >= 0.0 and prog.max() < 1.0
    for ep in np.unique(ep_col):
        p = prog[ep_col == ep]
        np.testing.assert_allclose(p, np.arange(len(p)) / len(p), atol=1e-6)
        assert p[0] == 0.0 and np.all(np.diff(p) > 0)


def test_stats_are_recomputed_for_the_new_episodes(segmented):
    store, _, out, _ = segmented
    ds = store.open_dataset(out)
    table = ds.hf_dataset.with_format("numpy")[:]
    prog = np.asarray(table["progress"]).reshape(-1)
    action = np.stack(table["action"])
    np.testing.assert_allclose(ds.meta.stats["progress"]["max"], [prog.max()], atol=1e-6)
    np.testing.assert_allclose(ds.meta.stats["action"]["mean"], action.mean(0), atol=1e-5)
