"""Store: atomic publish, lock, lineage, errors."""

from __future__ import annotations

import json
import multiprocessing as mp
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from insight.schemas import DatasetRef, SourceFile
from insight.storage import Store, StoreError, open_store


def _write(pub, payload: str = "x") -> None:
    (pub.path / "meta").mkdir()
    (pub.path / "meta" / "info.json").write_text(
        json.dumps({"total_episodes": 2, "total_frames": 10})
    )
    (pub.path / "data.txt").write_text(payload)


def test_publish_versions_and_lineage(tmp_store: Store):
    with tmp_store.publish("demos", stage="ingest", config={"fps": 20}) as pub:
        _write(pub, "a")
        pub.sources.append(SourceFile(path="/raw/a.mcap", sha256="ab" * 32))
    assert pub.ref == DatasetRef(name="demos", version=1)
    with tmp_store.publish("demos", stage="ingest", config={"fps": 20}) as pub2:
        _write(pub2, "b")
    assert tmp_store.versions("demos") == [1, 2]
    assert tmp_store.resolve("demos") == DatasetRef(name="demos", version=2)
    rec = tmp_store.lineage("demos@v1")
    assert rec.num_episodes == 2 and rec.num_frames == 10
    assert rec.sources[0].path == "/raw/a.mcap"
    assert rec.content_hash != tmp_store.lineage("demos@v2").content_hash
    assert (tmp_store.path("demos@v1") / "data.txt").read_text() == "a"
    assert (
        json.loads((tmp_store.path("demos@v1") / "lineage.json").read_text())["stage"] == "ingest"
    )
    assert not any((tmp_store.root / "staging").iterdir())


def test_three_generations(tmp_store: Store):
    with tmp_store.publish("raw", stage="ingest") as a:
        _write(a)
        a.sources.append(SourceFile(path="demo0.mcap", sha256="0" * 64))
    with tmp_store.publish("prims", stage="segment", parents=[a.ref]) as b:
        _write(b)
    with tmp_store.publish("policy", kind="checkpoint", stage="train", parents=["prims"]) as c:
        (c.path / "model.bin").write_bytes(b"\0")
    tree = tmp_store.ancestry("policy")
    assert tree["record"].kind == "checkpoint"
    mid = tree["parents"][0]
    assert str(mid["record"].ref) == "prims@v1"
    leaf = mid["parents"][0]["record"]
    assert str(leaf.ref) == "raw@v1" and leaf.sources[0].path == "demo0.mcap"


def test_failure_inside_publish_leaves_nothing(tmp_store: Store):
    with tmp_store.publish("demos", stage="ingest") as pub:
        _write(pub)
    with pytest.raises(RuntimeError):
        with tmp_store.publish("demos", stage="ingest") as pub:
            _write(pub)
            raise RuntimeError("boom")
    assert tmp_store.versions("demos") == [1]
    assert not any((tmp_store.root / "staging").iterdir())


_KILL_SCRIPT = """
import sys, time, json
from insight.storage import open_store
s = open_store(sys.argv[1])
with s.publish("demos", stage="ingest") as pub:
    (pub.path / "half.bin").write_bytes(b"x" * 1000)
    print("STAGED", flush=True)
    time.sleep(60)
"""


def test_killed_mid_publish_keeps_catalog_and_gc_cleans(tmp_store: Store):
    with tmp_store.publish("demos", stage="ingest") as pub:
        _write(pub)
    proc = subprocess.Popen(
        [sys.executable, "-c", _KILL_SCRIPT, str(tmp_store.root)], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout.readline().strip() == "STAGED"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    staged = list((tmp_store.root / "staging").iterdir())
    assert len(staged) == 1  # the crash left its staging dir behind...
    assert tmp_store.versions("demos") == [1]  # ...but no visible version
    assert (tmp_store.path("demos@v1") / "data.txt").exists()
    removed = tmp_store.gc()
    assert staged[0] in removed and not staged[0].exists()


def _publisher(root: str, tag: str, q) -> None:
    s = open_store(root)
    try:
        with s.publish("shared", stage="ingest") as pub:
            (pub.path / "who").write_text(tag)
            time.sleep(0.3)
        q.put(("ok", pub.ref.version))
    except Exception as e:  # noqa: BLE001
        q.put(("err", str(e)))


def test_concurrent_publishers_get_successive_versions(tmp_store: Store):
    tmp_store.root.mkdir(parents=True)
    q = mp.get_context("spawn").Queue()
    procs = [
        mp.get_context("spawn").Process(target=_publisher, args=(str(tmp_store.root), t, q))
        for t in ("a", "b")
    ]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
    results = sorted(q.get(timeout=5) for _ in procs)
    assert results == [("ok", 1), ("ok", 2)]
    whos = {(tmp_store.path(f"shared@v{v}") / "who").read_text() for v in (1, 2)}
    assert whos == {"a", "b"}


@pytest.mark.parametrize(
    "ref,msg",
    [
        ("nope", "unknown dataset 'nope'"),
        ("demos@v9", "unknown version demos@v9"),
        ("Bad Name!", "malformed"),
    ],
)
def test_bad_refs(tmp_store: Store, ref: str, msg: str):
    with tmp_store.publish("demos", stage="ingest") as pub:
        _write(pub)
    with pytest.raises(StoreError, match=msg):
        tmp_store.lineage(ref)


def test_kind_clash_and_bad_name(tmp_store: Store):
    with tmp_store.publish("demos", stage="ingest") as pub:
        _write(pub)
    with pytest.raises(StoreError, match="already holds datasets"):
        with tmp_store.publish("demos", kind="checkpoint", stage="train") as pub:
            (pub.path / "m").write_text("1")
    with pytest.raises(StoreError, match="malformed"):
        with tmp_store.publish("UPPER", stage="ingest"):
            pass
    assert tmp_store.versions("demos") == [1]


def test_unwritable_root(tmp_path: Path):
    blocker = tmp_path / "file"
    blocker.write_text("not a dir")
    with pytest.raises(StoreError, match="not writable"):
        with open_store(blocker / "store").publish("demos", stage="ingest"):
            pass
