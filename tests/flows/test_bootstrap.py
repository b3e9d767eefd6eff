"""The `bootstrap` flow at smoke size: its demos are recorded under the store, where the demo
dataset's lineage points, and a rerun reuses them unless they were removed."""

from __future__ import annotations


def test_bootstrap_records_under_the_store_and_reruns_from_its_cache(prefect_harness, tmp_store):
    from insight.flows.bootstrap import bootstrap

    def run():
        return bootstrap("drawer_close", demos=1, train_steps=2, store=str(tmp_store.root))

    first = run()
    (mcap,) = (tmp_store.layout.recordings / "drawer_close" / "drawer_open-mcap").glob("*.mcap")
    assert tmp_store.lineage(first.checkpoint).kind == "checkpoint"
    recorded = mcap.stat().st_mtime_ns

    run()
    assert mcap.stat().st_mtime_ns == recorded  # the record task's cached result, same files

    mcap.unlink()
    run()
    assert mcap.is_file() and mcap.stat().st_mtime_ns != recorded  # recorded again
