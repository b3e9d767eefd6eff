"""The Prefect flow `train`: one gpu-tagged task, a published checkpoint with its lineage
artifact."""

from __future__ import annotations

import json


def test_train_flow_publishes_checkpoint_and_lineage_artifact(
    prefect_harness, tiny_dataset, tmp_store
):
    from prefect.artifacts import Artifact

    from insight.flows.train import train_flow, train_task

    assert "gpu" in train_task.tags
    ref = train_flow(
        str(tiny_dataset), "cpu-small", steps=2, out="flow-policy", store=str(tmp_store.root)
    )
    rec = tmp_store.lineage(ref)
    assert rec.kind == "checkpoint" and rec.extra["steps"] == 2 and rec.flow_run_id
    (row,) = json.loads(
        Artifact.get("checkpoint-flow-policy").data
    )  # a table artifact's data is JSON text
    assert row["version"] == str(rec.ref) and row["holds"].startswith("2 steps, final loss ")
