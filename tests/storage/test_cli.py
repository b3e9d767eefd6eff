"""`insight store` / `insight lineage` on a store built by the test, and their errors."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from insight.cli.main import app
from insight.schemas import SourceFile

runner = CliRunner()


def _build(store):
    with store.publish("raw", stage="ingest") as a:
        (a.path / "meta").mkdir()
        (a.path / "meta" / "info.json").write_text(
            json.dumps({"total_episodes": 3, "total_frames": 30})
        )
        a.sources.append(SourceFile(path="demo_000.mcap", sha256="f" * 64))
    with store.publish("prims", stage="segment", parents=[a.ref]) as b:
        (b.path / "x").write_text("1")


def test_ls_show_lineage(tmp_store):
    _build(tmp_store)
    r = runner.invoke(app, ["store", "ls", "--store", str(tmp_store.root)])
    assert r.exit_code == 0, r.output
    assert "raw@v1" in r.output and "prims@v1" in r.output
    r = runner.invoke(app, ["store", "show", "raw@v1"])
    assert r.exit_code == 0 and '"stage": "ingest"' in r.output
    r = runner.invoke(app, ["lineage", "prims"])
    assert r.exit_code == 0
    assert "prims@v1" in r.output and "raw@v1" in r.output and "demo_000.mcap" in r.output


def test_errors_are_one_line_and_nonzero(tmp_store, tmp_path):
    _build(tmp_store)
    for args, needle in [
        (["store", "show", "nope"], "unknown dataset"),
        (["store", "show", "raw@v7"], "unknown version"),
        (["lineage", "Bad Name"], "malformed"),
    ]:
        r = runner.invoke(app, args)
        assert r.exit_code == 2, (args, r.output)
        assert r.output.strip().startswith("error:") and needle in r.output
        assert len(r.output.strip().splitlines()) == 1
    blocker = tmp_path / "f"
    blocker.write_text("x")
    r = runner.invoke(app, ["store", "gc", "--store", str(blocker / "s")])
    assert r.exit_code != 0
    assert not (blocker.parent / "s").exists()


def test_lineage_prints_a_shared_ancestor_once_and_a_checkpoints_training(tmp_store):
    _build(tmp_store)
    with tmp_store.publish("acquired", stage="acquire-accepted", parents=["raw"]) as c:
        (c.path / "x").write_text("2")
    with tmp_store.publish("merged", stage="merge", parents=["prims", "acquired"]) as m:
        (m.path / "x").write_text("3")
    with tmp_store.publish("policy", kind="checkpoint", stage="train", parents=[m.ref]) as p:
        (p.path / "w").write_text("4")
        p.extra.update(steps=300, final_loss=0.01234, preset="cpu-small")
    r = runner.invoke(app, ["lineage", "policy", "--store", str(tmp_store.root)])
    assert r.exit_code == 0, r.output
    assert "300 steps, final loss 0.0123, preset cpu-small" in r.output and " ep," not in r.output
    assert (
        r.output.count("raw@v1") == 2 and r.output.count("demo_000.mcap") == 1
    )  # the second is a reference
    assert "raw@v1 (shown above)" in r.output
    r = runner.invoke(app, ["store", "ls", "--store", str(tmp_store.root)])
    assert "300 steps" in r.output and "3 episodes, 30 frames" in r.output


def test_a_dataset_version_carries_a_lerobot_card_with_its_lineage(tmp_store, tmp_path):
    from tests.policy.conftest import build_dataset

    with tmp_store.publish("tiny", stage="ingest") as pub:
        pub.path.rmdir()
        build_dataset(pub.path)
        pub.sources.append(SourceFile(path="demo_000.mcap", sha256="f" * 64))
    card = (tmp_store.path(pub.ref) / "README.md").read_text()
    assert (
        card.startswith("---\n") and "LeRobot" in card and "insight" in card
    )  # the hub card's front matter
    rec = tmp_store.lineage(pub.ref)
    assert (
        f"InSight dataset `{rec.ref}`" in card
        and rec.content_hash in card
        and "demo_000.mcap" in card
    )
    assert '"codebase_version"' in card  # LeRobot's dataset structure section
    tmp_store.open_dataset(pub.ref)  # still a dataset LeRobot loads


def test_bundle_import_and_lineage_of_an_imported_version(tmp_store, tmp_path):
    _build(tmp_store)
    out, other = tmp_path / "bundle", tmp_path / "other"
    r = runner.invoke(
        app, ["store", "bundle", "prims@v1", "--out", str(out), "--store", str(tmp_store.root)]
    )
    assert r.exit_code == 0, r.output
    r = runner.invoke(app, ["store", "import", str(out), "--store", str(other)])
    assert r.exit_code == 0 and "imported prims@v1" in r.output, r.output
    r = runner.invoke(app, ["lineage", "prims@v1", "--store", str(other)])
    assert r.exit_code == 0 and "raw@v1 (not in this store)" in r.output, r.output
    r = runner.invoke(app, ["store", "import", str(tmp_path / "nothing"), "--store", str(other)])
    assert r.exit_code != 0 and "no versions" in r.output and "Traceback" not in r.output
