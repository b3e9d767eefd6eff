"""Bundles: a few store versions as a plain folder tree, to ship or move between stores.

A bundle holds `<kind>s/<name>/v<N>/` exactly as a store lays them out (each with its
`lineage.json`), plus a README listing them and the ancestors they came from, which the bundle
does not hold. Importing adopts each version under its own NAME@vN with its record unchanged, so
the lineage, content hash and code version of a shipped base stay the ones it was built with.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from insight.schemas import DatasetRef, LineageRecord
from insight.storage.layout import KINDS, StoreLayout
from insight.storage.store import Store, StoreError


def bundle_versions(root: Path) -> list[Path]:
    """The version directories of a bundle (or of a store root), datasets before checkpoints."""
    dirs = [
        d
        for kind in KINDS
        for d in sorted(StoreLayout(root).kind_dir(kind).glob("*/v*"))
        if (d / "lineage.json").is_file()
    ]
    if not dirs:
        raise StoreError(f"{root}: no versions (expected <kind>s/<name>/v<N>/lineage.json)")
    return dirs


def export_bundle(store: Store, refs: list[str], out: Path) -> list[DatasetRef]:
    """Copy `refs` (pinned) with their records into the folder `out` (created; must not exist)."""
    if out.exists():
        raise StoreError(f"{out} exists: a bundle is written into a new folder")
    recs = [store.lineage(r) for r in refs]
    try:
        for rec in recs:
            shutil.copytree(
                store.path(rec.ref),
                StoreLayout(out).version_dir(rec.kind, rec.ref.name, rec.ref.number),
            )
        (out / "README.md").write_text(_readme(store, recs))
    except BaseException:
        shutil.rmtree(out, ignore_errors=True)
        raise
    return [rec.ref for rec in recs]


def import_bundle(store: Store, root: Path) -> list[DatasetRef]:
    """Adopt every version of the bundle at `root` (already present with the same content: kept)."""
    return [store.adopt(d) for d in bundle_versions(root)]


def _readme(store: Store, recs: list[LineageRecord]) -> str:
    lines = [
        "# InSight store bundle",
        "",
        "Import with `insight store import <this folder>`.",
        "",
        "| version | kind | holds | stage | code | parents |",
        "|---|---|---|---|---|---|",
    ]
    held, seen = {str(r.ref) for r in recs}, set()

    def row(rec: LineageRecord) -> None:
        if str(rec.ref) in seen:
            return
        seen.add(str(rec.ref))
        where = "" if str(rec.ref) in held else " (ancestor, not in the bundle)"
        lines.append(
            f"| {rec.ref}{where} | {rec.kind} | {rec.summary()} | {rec.stage} | {rec.code_version} "
            f"| {', '.join(map(str, rec.parents)) or 'none'} |"
        )
        for p in rec.parents:
            if store.holds(p):
                row(store.lineage(p))

    for rec in recs:
        row(rec)
    return "\n".join(lines) + "\n"
