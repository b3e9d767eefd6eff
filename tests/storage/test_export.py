"""`insight store export`: a dataset version as a standalone LeRobot dataset folder that
`LeRobotDataset(repo_id, root=...)` loads and `push_to_hub` uploads; the store is left as it was."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from insight.cli.main import app
from tests.segmentation.factory import Phase, publish_demos, read_barcode, synth_demo

runner = CliRunner()
REPO = "someorg/tiny-demos"


def _files(root: Path) -> dict[str, str]:
    return {
        p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


@pytest.fixture
def produced(tmp_store):
    """A two-episode dataset written by the test factories and published like ingest's output,
    plus a checkpoint version (not exportable)."""
    rng = np.random.default_rng(0)
    phases = [Phase("reach", 8, (0.006, 0, 0, 0, 0, 0)), Phase("close gripper", 6, gripper=1.0)]
    ref = publish_demos(tmp_store, "tiny-demos", [synth_demo(phases, rng) for _ in range(2)])
    with tmp_store.publish("tiny-policy", kind="checkpoint", stage="train", parents=[ref]) as pub:
        (pub.path / "weights.bin").write_bytes(b"w")
    return tmp_store, ref


def test_export_loads_with_lerobot_and_leaves_the_store_alone(produced, tmp_path, monkeypatch):
    from huggingface_hub import DatasetCard
    from lerobot.datasets import lerobot_dataset
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    store, ref = produced
    before = _files(store.root)
    out = tmp_path / "export"
    r = runner.invoke(
        app, ["store", "export", str(ref), "--repo-id", REPO, "--out", str(out), "--tag", "demo"]
    )
    assert r.exit_code == 0, r.output
    assert f"exported {ref} as {REPO}" in r.output
    assert _files(store.root) == before  # nothing written, nothing touched

    assert sorted(p.name for p in out.iterdir()) == ["README.md", "data", "meta", "videos"]
    rec = store.lineage(ref)
    assert json.loads((out / "meta" / "insight_lineage.json").read_text()) == json.loads(
        rec.model_dump_json()
    )
    card = DatasetCard.load(out / "README.md")
    assert {"LeRobot", "insight", "demo"} <= set(card.data.tags)
    assert f"path={REPO}" in card.text and f"InSight dataset `{ref}`" in card.text

    ds = LeRobotDataset(REPO, root=out)
    assert (ds.repo_id, ds.num_episodes, len(ds)) == (REPO, 2, rec.num_frames)
    last = ds[len(ds) - 1]  # the videos decode: the frame shows its own index as a barcode
    assert read_barcode(last["observation.images.scene"]) == int(last["frame_index"])

    calls: dict[str, dict] = {}

    class FakeApi:  # push_to_hub as far as the network: what it would upload, and the tag
        def __getattr__(self, name):
            return lambda *a, **kw: calls.setdefault(name, kw)

    monkeypatch.setattr(lerobot_dataset, "HfApi", FakeApi)
    monkeypatch.setattr(DatasetCard, "push_to_hub", lambda self, **kw: calls.setdefault("card", kw))
    ds.push_to_hub(tags=["insight"])
    upload = calls["upload_folder"]
    assert upload["folder_path"] == out and upload["repo_id"] == REPO
    assert calls["create_tag"]["tag"] == "v3.0" and calls["card"]["repo_id"] == REPO


def test_export_errors_are_one_line(produced, tmp_path):
    store, ref = produced
    before = _files(store.root)
    taken = tmp_path / "taken"
    taken.mkdir()
    (taken / "x").write_text("keep")
    for args, needle in [
        (["tiny-demos@v9"], "unknown version tiny-demos@v9"),
        (["nope@v1"], "unknown dataset 'nope'"),
        (["tiny-policy@v1"], "tiny-policy@v1 is a checkpoint, not a dataset"),
        ([str(ref), "--repo-id", "no-org"], "expected ORG/NAME"),
        ([str(ref), "--repo-id", "org/bad name"], "Repo id must use"),
        ([str(ref), "--out", str(taken)], "exists and is not an empty folder"),
        ([str(ref), "--out", str(store.root / "x")], "is inside the store"),
    ]:
        argv = ["store", "export", *args]
        argv += [] if "--repo-id" in args else ["--repo-id", REPO]
        argv += [] if "--out" in args else ["--out", str(tmp_path / "new")]
        r = runner.invoke(app, argv)
        assert r.exit_code == 2, (args, r.output)
        assert r.output.strip().startswith("error:") and needle in r.output, r.output
        assert len(r.output.strip().splitlines()) == 1
    assert not (tmp_path / "new").exists() and (taken / "x").read_text() == "keep"
    assert not list(tmp_path.glob(".*export*"))  # no staging left behind
    assert _files(store.root) == before
