"""The per-flow-run VLM ledger, published as a Prefect table artifact by the orchestration layer."""

from __future__ import annotations

import json

from prefect import flow, task

from insight.orchestration.artifacts import publish_ledger_artifact
from insight.orchestration.runs import current_flow_run_id
from insight.vlm import make_vlm, summarize

PLAN = {
    "primitive_sequence": ["close gripper", "tip the cup"],
    "step_notes": ["", ""],
    "skill_gaps": ["tip the cup"],
    "reasoning": "",
    "confidence": 0.8,
    "requires_new_primitive": True,
}


def test_ledger_artifact_counts_calls_hits_and_tokens(
    prefect_harness, server, tmp_store, monkeypatch
):
    monkeypatch.setenv("OPENAI_API_KEY", "sk-ledger-test-000")
    server.push(json.dumps(PLAN))
    cfg = {
        "type": "openai",
        "model": "m",
        "base_url": server.url + "/v1",
        "pricing": {"input_per_mtok": 1.0, "output_per_mtok": 2.0},
    }

    @task
    def ask() -> None:  # each task builds its own VLM; the ledger file is shared per run
        vlm = make_vlm(cfg, store=tmp_store, flow_run_id=current_flow_run_id())
        vlm.plan("tip the cup", ["close gripper"])

    @flow(name="vlm-ledger-test")
    def run() -> tuple[str | None, str]:
        ask()
        ask()
        run_id = current_flow_run_id()
        return publish_ledger_artifact(make_vlm(cfg, store=tmp_store).ledger, run_id), run_id

    key, run_id = run()
    assert server.count == 1  # the second task hit the cache
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import ArtifactFilter, ArtifactFilterKey

    with get_client(sync_client=True) as client:
        (art,) = client.read_artifacts(
            artifact_filter=ArtifactFilter(key=ArtifactFilterKey(any_=[key]))
        )
    rows = json.loads(art.data) if isinstance(art.data, str) else art.data
    plan_row, total = rows
    assert plan_row["role"] == "plan" and plan_row["calls"] == "2" and plan_row["cache_hits"] == "1"
    assert (plan_row["requests"], plan_row["input_tokens"], plan_row["output_tokens"]) == (
        "1",
        "120",
        "30",
    )
    assert plan_row["cost_usd"] == f"{(120 * 1.0 + 30 * 2.0) / 1e6:.4f}"
    assert total["role"] == "total" and run_id in art.description


def test_summary_and_publish_outside_a_run(tmp_store):
    vlm = make_vlm({"type": "sim"}, store=tmp_store)
    assert current_flow_run_id() is None
    assert publish_ledger_artifact(vlm.ledger, None) is None
    assert summarize([]) == []
