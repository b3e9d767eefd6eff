"""A LeRobot dataset card (`README.md`) for each dataset version: LeRobot's own card template, with
the version's lineage (stage, parents, sources, hashes) as its description."""

from __future__ import annotations

import json
from pathlib import Path

from insight.schemas import LineageRecord


def lineage_markdown(rec: LineageRecord) -> str:
    rows = [
        ("stage", rec.stage),
        ("parents", ", ".join(f"`{p}`" for p in rec.parents) or "none"),
        ("holds", rec.summary()),
        ("code version", rec.code_version),
        ("config hash", rec.config_hash),
        ("content hash", rec.content_hash),
        ("flow run", rec.flow_run_id or "none"),
        ("created", rec.created.isoformat(timespec="seconds")),
    ]
    lines = [
        f"InSight dataset `{rec.ref}`.",
        "",
        "| lineage | |",
        "|---|---|",
        *(f"| {k} | {v} |" for k, v in rows),
    ]
    if rec.sources:
        lines += ["", "Sources:", "", *(f"- `{s.path}` sha256 `{s.sha256}`" for s in rec.sources)]
    return "\n".join(lines)


def write_dataset_card(root: Path, rec: LineageRecord) -> None:
    """`root/README.md`, as `LeRobotDataset.push_to_hub` would write it, plus the lineage (only
    for a LeRobot dataset: its meta/info.json names a codebase_version)."""
    info = root / "meta" / "info.json"
    if not info.is_file() or "codebase_version" not in json.loads(info.read_text()):
        return
    from lerobot.datasets.io_utils import load_info
    from lerobot.datasets.utils import create_lerobot_dataset_card

    card = create_lerobot_dataset_card(
        tags=["insight"],
        dataset_info=load_info(root),
        repo_id=f"insight/{rec.ref.name}",
        dataset_description=lineage_markdown(rec),
    )
    (root / "README.md").write_text(str(card))
