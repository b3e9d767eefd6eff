"""Prefect artifacts: lineage (one key per dataset, checkpoint or report name, `<kind>-<name>`, so
the UI shows each one's history) and a flow run's VLM ledger."""

from __future__ import annotations

from prefect.artifacts import create_table_artifact
from prefect.context import get_run_context

from insight.schemas import LineageRecord
from insight.schemas.dataset import slug
from insight.vlm.ledger import Ledger, summarize


def artifact_key(prefix: str, name: str) -> str:
    """Prefect keys allow lowercase letters, digits and dashes only."""
    return slug(f"{prefix}-{name}", keep="a-z0-9-")


def lineage_row(rec: LineageRecord) -> dict[str, str]:
    return {
        "version": str(rec.ref),
        "kind": rec.kind,
        "stage": rec.stage,
        "parents": ", ".join(str(p) for p in rec.parents) or "none",
        "sources": str(len(rec.sources)),
        "holds": rec.summary(),
        "code": rec.code_version,
        "config": rec.config_hash,
        "content": rec.content_hash[:16],
        "flow_run": rec.flow_run_id or "-",
        "created": rec.created.isoformat(timespec="seconds"),
    }


def publish_lineage_artifact(rec: LineageRecord) -> str | None:
    """Write the lineage of a version as a table artifact keyed `<kind>-<name>`.

    Outside a Prefect run this is a no-op that returns None.
    """
    try:
        get_run_context()
    except Exception:  # noqa: BLE001 - no active flow/task run
        return None
    key = artifact_key(rec.kind, rec.ref.name)
    create_table_artifact(
        key=key,
        table=[lineage_row(rec)],
        description=f"Lineage of {rec.kind} {rec.ref}",
    )
    return key


def publish_ledger_artifact(ledger: Ledger, flow_run_id: str | None) -> str | None:
    """Publish a flow run's VLM calls as a table artifact; a no-op without a run."""
    if flow_run_id is None:
        return None
    records = ledger.for_run(flow_run_id)
    key = artifact_key("vlm-ledger", flow_run_id[:8])
    create_table_artifact(
        key=key,
        table=summarize(records),
        description=f"VLM calls of flow run {flow_run_id}: {len(records)} calls, "
        f"{sum(r.cached for r in records)} from cache",
    )
    return key
