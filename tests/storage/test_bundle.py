"""Store bundles: versions travel to another store with their lineage records unchanged."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from insight.storage import Store, StoreError, open_store
from insight.storage.bundle import export_bundle, import_bundle


def _publish(store: Store, name: str, payload: str, kind: str = "dataset", parents=()) -> str:
    with store.publish(
        name, kind=kind, stage="test", parents=list(parents), config={"p": payload}
    ) as pub:
        (pub.path / "meta").mkdir()
        (pub.path / "meta" / "info.json").write_text(
            json.dumps({"total_episodes": 1, "total_frames": 3})
        )
        (pub.path / "data.txt").write_text(payload)
    return str(pub.ref)


@pytest.fixture
def source(tmp_path: Path) -> Store:
    st = open_store(tmp_path / "a")
    demos = _publish(st, "demos", "raw")
    prims = _publish(st, "prims", "segmented", parents=[demos])
    _publish(st, "prims-policy", "weights", kind="checkpoint", parents=[prims])
    return st


def test_bundle_round_trip_keeps_records_and_skips_the_ancestor(source: Store, tmp_path: Path):
    out = tmp_path / "bundle"
    assert [str(r) for r in export_bundle(source, ["prims@v1", "prims-policy@v1"], out)] == [
        "prims@v1",
        "prims-policy@v1",
    ]
    readme = (out / "README.md").read_text()
    assert "demos@v1 (ancestor, not in the bundle)" in readme and "| prims@v1 | dataset" in readme
    dest = open_store(tmp_path / "b")
    assert [str(r) for r in import_bundle(dest, out)] == ["prims@v1", "prims-policy@v1"]
    for ref in ("prims@v1", "prims-policy@v1"):
        assert dest.lineage(ref) == source.lineage(
            ref
        )  # created, code version, hashes: all as built
        assert (dest.path(ref) / "data.txt").read_text() == (
            source.path(ref) / "data.txt"
        ).read_text()
    tree = dest.ancestry("prims-policy@v1")
    assert tree["parents"][0]["parents"][0]["record"] is None  # demos@v1 stayed behind
    assert import_bundle(dest, out) and dest.versions("prims") == [1]  # again: kept, not duplicated
    _publish(dest, "prims", "more")  # the store goes on versioning after an import
    assert dest.versions("prims") == [1, 2]


def test_import_refuses_other_content_under_the_same_version(source: Store, tmp_path: Path):
    out = tmp_path / "bundle"
    export_bundle(source, ["prims@v1"], out)
    dest = open_store(tmp_path / "b")
    _publish(dest, "prims", "something else")
    with pytest.raises(StoreError, match="prims@v1 is already in store .* with other content"):
        import_bundle(dest, out)
    assert (dest.path("prims@v1") / "data.txt").read_text() == "something else"


def test_import_refuses_a_tampered_version(source: Store, tmp_path: Path):
    out = tmp_path / "bundle"
    export_bundle(source, ["prims@v1"], out)
    (out / "datasets" / "prims" / "v1" / "data.txt").write_text("edited")
    dest = open_store(tmp_path / "b")
    with pytest.raises(StoreError, match="content does not match the content hash"):
        import_bundle(dest, out)
    assert dest.list() == []


def test_bad_bundles_are_one_line_errors(source: Store, tmp_path: Path):
    with pytest.raises(StoreError, match="no versions"):
        import_bundle(open_store(tmp_path / "b"), tmp_path)
    out = tmp_path / "bundle"
    export_bundle(source, ["prims@v1"], out)
    with pytest.raises(StoreError, match="exists"):
        export_bundle(source, ["prims@v1"], out)
    (out / "datasets" / "prims" / "v1" / "lineage.json").write_text("{")
    with pytest.raises(StoreError, match="not a store version directory"):
        import_bundle(open_store(tmp_path / "c"), out)


def test_the_shipped_flip_base_imports(tmp_path: Path):
    from insight.flows.bootstrap import import_shipped_base, shipped_base

    path = shipped_base("flip")
    assert path is not None, "assets/bases/flip is missing"
    dest = open_store(tmp_path / "s")
    base = import_shipped_base(dest, "flip")
    rec = dest.lineage(base.checkpoint)
    assert (
        rec.kind == "checkpoint"
        and rec.extra["vocabulary"]
        and rec.parents[0] == dest.resolve(base.dataset)
    )
    assert dest.open_dataset(base.dataset).meta.total_episodes == 660
    with pytest.raises(StoreError, match="no shipped base for skill 'sweep'"):
        import_shipped_base(dest, "sweep")
    shutil.rmtree(dest.root)
