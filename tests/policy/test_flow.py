"""The Prefect flow `train`: one gpu-tagged task, a published checkpoint with lineage."""

from __future__ import annotations


def test_train_flow_publishes_checkpoint(prefect_harness, tiny_dataset, tmp_store):
    from insight.flows.train import train_flow, train_task

    assert "gpu" in train_task.tags
    ref = train_flow(str(tiny_dataset), "cpu-small", steps=2, out="flow-policy", store=str(tmp_store.root))
    rec = tmp_store.lineage(ref)
    assert rec.kind == "checkpoint" and rec.extra["steps"] == 2 and rec.flow_run_id
