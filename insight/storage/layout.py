"""Where everything lives under a store root: every sub-folder is named here, once.

catalog.sqlite            the catalog of a local store (one row per published version)
<kind>s/<name>/v<N>/      an immutable version directory (+ lineage.json)
staging/                  versions being written; never visible in the catalog
locks/<name>.lock         one writer per name at a time
prefect-results/          Prefect's persisted task results (small JSON manifests)
runs/                     training run directories (resumable checkpoints)
cache/ingest, cache/backbones   decode cache, built backbones
acquisition/              trial buffers of the flywheel
recordings/<skill>/       scripted MCAP demos a bootstrap recorded (its datasets' sources)
segmentation/             cached segmentation work
vlm-cache/, vlm-ledger/   VLM response cache, per-flow-run call ledgers
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

KINDS = ("dataset", "checkpoint", "report")


@dataclass(frozen=True)
class StoreLayout:
    root: Path

    def __post_init__(self) -> None:
        object.__setattr__(self, "root", Path(self.root))

    @property
    def catalog(self) -> Path:
        return self.root / "catalog.sqlite"

    @property
    def staging(self) -> Path:
        return self.root / "staging"

    @property
    def locks(self) -> Path:
        return self.root / "locks"

    def lock(self, name: str) -> Path:
        return self.locks / f"{name}.lock"

    def kind_dir(self, kind: str) -> Path:
        return self.root / f"{kind}s"

    def version_dir(self, kind: str, name: str, version: int) -> Path:
        return self.kind_dir(kind) / name / f"v{version}"

    @property
    def prefect_results(self) -> Path:
        return self.root / "prefect-results"

    @property
    def runs(self) -> Path:
        return self.root / "runs"

    @property
    def cache(self) -> Path:
        return self.root / "cache"

    @property
    def ingest_cache(self) -> Path:
        return self.cache / "ingest"

    @property
    def acquisition(self) -> Path:
        return self.root / "acquisition"

    @property
    def recordings(self) -> Path:
        return self.root / "recordings"

    @property
    def segmentation(self) -> Path:
        return self.root / "segmentation"

    @property
    def vlm_cache(self) -> Path:
        return self.root / "vlm-cache"

    @property
    def vlm_ledger(self) -> Path:
        return self.root / "vlm-ledger"
