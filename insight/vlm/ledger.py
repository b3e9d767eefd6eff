"""Per-flow-run accounting of VLM calls: how many, how many cached, latency, tokens, cost.

Records go to memory and, when the VLM has a store, to `<store root>/vlm-ledger/<run>.jsonl`
(one line per call), so every task of a flow run adds to the same ledger. The run id is passed
in by the orchestration layer (`make_vlm(..., flow_run_id=...)`); this module knows no Prefect.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

from pydantic import BaseModel, Field

from insight.storage.layout import StoreLayout


class CallRecord(BaseModel):
    role: str
    backend: str
    model: str
    prompt: str  # prompt id, e.g. "plan.v1#1a2b3c4d"; "-" where no prompt is used
    cached: bool = False
    ok: bool = True
    error: str = ""
    attempts: int = 0  # HTTP requests made (0 on a cache hit)
    latency_s: float = 0.0
    input_tokens: int | None = None
    output_tokens: int | None = None
    cost_usd: float | None = None
    flow_run_id: str | None = None
    time: datetime = Field(default_factory=lambda: datetime.now(UTC))


class Ledger:
    """Calls of one VLM; `flow_run_id` (set by whoever runs it in a flow) files them by run."""

    def __init__(self, root: Path | None = None, flow_run_id: str | None = None) -> None:
        self.root = Path(root) if root else None
        self.flow_run_id = flow_run_id
        self.records: list[CallRecord] = []

    @classmethod
    def in_store(cls, store_root: Path, flow_run_id: str | None = None) -> Ledger:
        return cls(StoreLayout(Path(store_root)).vlm_ledger, flow_run_id)

    def _file(self, flow_run_id: str | None) -> Path | None:
        return self.root / f"{flow_run_id or 'local'}.jsonl" if self.root else None

    def add(self, record: CallRecord) -> None:
        record.flow_run_id = record.flow_run_id or self.flow_run_id
        self.records.append(record)
        if path := self._file(record.flow_run_id):
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(path, "a") as f:  # one short line per append: safe across processes
                f.write(record.model_dump_json() + "\n")

    def for_run(self, flow_run_id: str | None) -> list[CallRecord]:
        """All records of a run: from disk when persisted (other tasks' calls too), else memory."""
        path = self._file(flow_run_id)
        if path is None:
            return [r for r in self.records if r.flow_run_id == flow_run_id]
        if not path.is_file():
            return []
        return [
            CallRecord.model_validate_json(line) for line in path.read_text().splitlines() if line
        ]


def summarize(records: list[CallRecord]) -> list[dict[str, str]]:
    """One row per role plus a total row: the table shown as the Prefect artifact."""

    def row(name: str, rs: list[CallRecord]) -> dict[str, str]:
        paid = [r for r in rs if not r.cached]
        tok_in = [r.input_tokens for r in rs if r.input_tokens is not None]
        tok_out = [r.output_tokens for r in rs if r.output_tokens is not None]
        costs = [r.cost_usd for r in rs if r.cost_usd is not None]
        return {
            "role": name,
            "calls": str(len(rs)),
            "cache_hits": str(len(rs) - len(paid)),
            "errors": str(sum(not r.ok for r in rs)),
            "requests": str(sum(r.attempts for r in rs)),
            "mean_latency_s": f"{sum(r.latency_s for r in paid) / len(paid):.3f}" if paid else "-",
            "input_tokens": str(sum(tok_in)) if tok_in else "-",
            "output_tokens": str(sum(tok_out)) if tok_out else "-",
            "cost_usd": f"{sum(costs):.4f}" if costs else "-",
            "prompts": ", ".join(sorted({r.prompt for r in rs})),
        }

    roles = sorted({r.role for r in records})
    return [row(role, [r for r in records if r.role == role]) for role in roles] + (
        [row("total", records)] if records else []
    )
