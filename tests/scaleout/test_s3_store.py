"""The store on a real S3-compatible server (moto server mode): catalog, races, cache, ingest."""

from __future__ import annotations

import threading

import boto3
import pytest

from insight.sim.recording import record_demos
from insight.storage import S3Store, StoreError, open_store


def _publish(url: str, name: str, text: str, barrier: threading.Barrier | None = None) -> str:
    st = open_store(url)
    with st.publish(name, kind="report", stage="test", config={"text": text}) as pub:
        (pub.path / "report.md").write_text(text)
        if barrier:
            barrier.wait()  # every publisher reads the catalog and claims a version at once
    return str(pub.ref)


def test_conditional_put_refuses_an_existing_version(bucket):
    st = open_store(f"s3://{bucket}/lab")
    assert isinstance(st, S3Store)
    assert st.claim("x", 1, {"first": True})
    assert not st.claim("x", 1, {"first": False})
    body = boto3.client("s3").get_object(Bucket=bucket, Key="lab/catalog/x/v1.json")["Body"].read()
    assert b'"first": true' in body


def test_concurrent_publishers_get_successive_versions(bucket):
    url = f"s3://{bucket}/lab"
    barrier, refs = (
        threading.Barrier(4, timeout=120),
        {},
    )  # a publisher that fails breaks it, not hangs

    def run(i: int) -> None:
        refs[i] = _publish(url, "race", f"publisher {i}", barrier)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    st = open_store(url)
    assert st.versions("race") == [1, 2, 3, 4]
    assert sorted(refs.values()) == [f"race@v{v}" for v in (1, 2, 3, 4)]
    for i, ref in refs.items():  # each version holds its own publisher's content
        assert (st.path(ref) / "report.md").read_text() == f"publisher {i}"
    assert len({st.lineage(r).content_hash for r in refs.values()}) == 4


def test_reads_are_cached_locally_and_versions_are_invisible_until_claimed(
    bucket, tmp_path, monkeypatch
):
    url = f"s3://{bucket}/lab"
    ref = _publish(url, "notes", "hello")
    st = open_store(url)
    assert (st.path(ref) / "report.md").read_text() == "hello"
    s3 = boto3.client("s3")
    for obj in s3.list_objects_v2(Bucket=bucket, Prefix="lab/objects/")["Contents"]:
        s3.delete_object(Bucket=bucket, Key=obj["Key"])
    assert (open_store(url).path(ref) / "report.md").read_text() == "hello"  # from the local cache
    monkeypatch.setenv("INSIGHT_CACHE", str(tmp_path / "fresh-cache"))
    with pytest.raises(StoreError, match="cannot download report.md of notes@v1"):
        open_store(url).path(ref)
    s3.put_object(Bucket=bucket, Key="lab/objects/orphan/report.md", Body=b"half a publish")
    assert open_store(url).versions("notes") == [1]


def test_ingest_publishes_to_s3_from_dask_workers(bucket, prefect_harness, tmp_path, monkeypatch):
    from insight.flows.ingest import ingest

    record_demos("pick_place", 2, tmp_path / "demos")
    url = f"s3://{bucket}/lab"
    report = ingest([str(tmp_path / "demos")], "demos", store=url, runner="dask-2")
    assert report.ref == "demos@v1" and report.count("decoded") == 2
    again = ingest([str(tmp_path / "demos")], "demos", store=url)  # decode results come from cache
    assert again.ref == "demos@v2" and again.count("cached") == 2
    keys = [
        o["Key"]
        for o in boto3.client("s3").list_objects_v2(Bucket=bucket, Prefix="lab/")["Contents"]
    ]
    assert {"lab/catalog/demos/v1.json", "lab/catalog/demos/v2.json"} <= set(keys)
    assert any(k.startswith("lab/objects/") and k.endswith("meta/info.json") for k in keys)
    local = open_store(url)
    assert any(
        (local.root / "prefect-results").iterdir()
    )  # Prefect results sit in the store's cache
    monkeypatch.setenv("INSIGHT_CACHE", str(tmp_path / "reader-cache"))  # another machine's reader
    reader = open_store(url)
    ds = reader.open_dataset("demos")
    assert ds.meta.total_episodes == 2 and reader.path("demos").is_relative_to(
        tmp_path / "reader-cache"
    )
    assert reader.lineage("demos@v1").content_hash == reader.lineage("demos@v2").content_hash
