"""Re-runs reuse decoded files; the Prefect flow caches per file and reports per-file outcomes; CLI
errors."""

from __future__ import annotations

import shutil

import pytest
from typer.testing import CliRunner

from insight.cli.main import app
from insight.ingest import IngestFailed, ingest_files
from insight.ingest.cache import cache_dir
from tests.ingest import recordings as rec


def test_rerun_reuses_cache(tmp_path, tmp_store, load):
    for i in range(2):
        rec.write_insight(tmp_path / "in" / f"d{i}.mcap", seed=i)
    first = ingest_files([tmp_path / "in"], "c", store=tmp_store)
    entries = {p: p.stat().st_mtime_ns for p in cache_dir(tmp_store.root).glob("*.npz")}
    assert [f.status for f in first.files] == ["decoded", "decoded"] and len(entries) == 2
    shutil.move(tmp_path / "in", tmp_path / "moved")  # the key is the content, not the path
    second = ingest_files([tmp_path / "moved"], "c", store=tmp_store)
    assert [f.status for f in second.files] == ["cached", "cached"]
    assert {p: p.stat().st_mtime_ns for p in cache_dir(tmp_store.root).glob("*.npz")} == entries
    assert second.ref == "c@v2" and load(tmp_store, second.ref).num_episodes == 2
    # the same files again: a new version whose content hash says it holds the same data
    assert tmp_store.lineage("c@v2").content_hash == tmp_store.lineage("c@v1").content_hash
    third = ingest_files(
        [tmp_path / "moved"], "c", store=tmp_store, fps=10
    )  # other settings: decode
    assert [f.status for f in third.files] == ["decoded", "decoded"]
    assert load(tmp_store, third.ref).fps == 10
    assert tmp_store.lineage(third.ref).content_hash != tmp_store.lineage("c@v1").content_hash


def _artifact_rows(key: str) -> list[dict]:
    import json

    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import ArtifactFilter, ArtifactFilterKey

    with get_client(sync_client=True) as client:
        arts = client.read_artifacts(
            artifact_filter=ArtifactFilter(key=ArtifactFilterKey(any_=[key]))
        )
    latest = max(arts, key=lambda a: a.created)
    data = latest.data if isinstance(latest.data, list) else json.loads(latest.data)
    return data


def test_flow_caches_tasks_and_reports(prefect_harness, tmp_path, tmp_store, load):
    from insight.flows.ingest import ingest

    for i in range(2):
        rec.write_insight(tmp_path / f"d{i}.mcap", seed=i)
    (tmp_path / "broken.mcap").write_bytes((tmp_path / "d0.mcap").read_bytes()[:500])
    args = dict(inputs=[str(tmp_path)], dataset="flowed", store=str(tmp_store.root))
    first = ingest(**args)
    assert [f.status for f in first.files] == ["failed", "decoded", "decoded"]
    rows = _artifact_rows("ingest-flowed")
    assert [(r["file"], r["outcome"]) for r in rows] == [
        ("broken.mcap", "failed"),
        ("d0.mcap", "decoded"),
        ("d1.mcap", "decoded"),
    ]
    assert "truncated or corrupt MCAP" in rows[0]["error"]
    assert _artifact_rows("dataset-flowed")[0]["version"] == "flowed@v1"
    second = ingest(**args)  # Prefect's cache answers: the decode tasks do not run
    assert [f.status for f in second.files] == ["failed", "cached", "cached"]
    assert load(tmp_store, second.ref).num_episodes == 2
    assert tmp_store.lineage(second.ref).flow_run_id is not None
    with pytest.raises(IngestFailed, match="--strict"):
        ingest(**args, strict=True)
    assert tmp_store.versions("flowed") == [1, 2]


def test_cli(tmp_path, tmp_store):
    runner = CliRunner()
    r = runner.invoke(app, ["ingest", str(tmp_path), "--dataset", "x", "--profile", "insigt"])
    assert (
        r.exit_code == 2
        and "unknown ingest preset 'insigt'" in r.output
        and "did you mean 'insight'" in r.output
    )
    r = runner.invoke(app, ["ingest", str(tmp_path / "nope"), "--dataset", "x"])
    assert r.exit_code == 2 and "no such file or directory" in r.output
    rec.write_insight(tmp_path / "d.mcap")
    r = runner.invoke(app, ["ingest", str(tmp_path), "--dataset", "x", "--no-prefect"])
    assert r.exit_code == 0, r.output
    assert "published x@v1" in r.output and tmp_store.versions("x") == [1]
    (tmp_path / "d.mcap").write_bytes(b"not an mcap file")
    r = runner.invoke(app, ["ingest", str(tmp_path), "--dataset", "x", "--no-prefect"])
    assert r.exit_code == 2 and "no good file" in r.output and tmp_store.versions("x") == [1]
