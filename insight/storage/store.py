"""The versioned store of LeRobot datasets, checkpoints and reports: one interface, two backends.

`open_store(root)` returns a `LocalStore` (a directory with a sqlite catalog,
`insight.storage.local`) or an `S3Store` (an S3-compatible object store, `insight.storage.s3`).
This base owns what does not depend on where versions live: reference resolution, kind checks,
ancestry and the publishing protocol (write into staging, then the backend's `_commit` numbers,
places and catalogs the version atomically, so a crash leaves no half version visible and
concurrent publishers of one name get successive versions). Folder names under the root:
`insight.storage.layout`.
"""

from __future__ import annotations

import builtins
import json
import os
import shutil
import uuid
from abc import ABC, abstractmethod
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from insight.config import config_hash
from insight.schemas import DatasetRef, LineageRecord, SourceFile
from insight.schemas.dataset import check_name
from insight.storage.hashing import code_version
from insight.storage.layout import KINDS, StoreLayout

LOCK_TIMEOUT_S = 120.0


class StoreError(Exception):
    """A store operation failed for a reason the user can act on (message is one line)."""


def pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class Publication:
    """A version being written. Write files under `path`; the store publishes on success."""

    def __init__(self, store: Store, name: str, kind: str, path: Path) -> None:
        self.store, self.name, self.kind, self.path = store, name, kind, path
        self.num_episodes = 0
        self.num_frames = 0
        self.extra: dict[str, Any] = {}
        self.sources: list[SourceFile] = []
        self._ref: DatasetRef | None = None

    @property
    def ref(self) -> DatasetRef:
        """The published version (after the `publish` block has ended without an error)."""
        if self._ref is None:
            raise StoreError(f"{self.name!r} is not published yet")
        return self._ref

    @ref.setter
    def ref(self, ref: DatasetRef) -> None:
        self._ref = ref


class Store(ABC):
    """A store handle. `flow_run_id`: the orchestrated run this handle publishes for (recorded in
    each version's lineage); the orchestration layer passes it, this package knows no Prefect."""

    root: Path

    def __init__(self, root: Path, *, flow_run_id: str | None = None) -> None:
        self.root = root
        self.layout = StoreLayout(root)
        self.flow_run_id = flow_run_id

    # ------------------------------------------------------- backend-specific
    @abstractmethod
    def ensure_writable(self) -> None:
        """Create what writing needs, or raise StoreError saying why the store cannot be written."""

    @abstractmethod
    def list(self, kind: str | None = None) -> list[LineageRecord]: ...

    @abstractmethod
    def versions(self, name: str) -> builtins.list[int]: ...

    @abstractmethod
    def lineage(self, ref: str | DatasetRef) -> LineageRecord: ...

    @abstractmethod
    def path(self, ref: str | DatasetRef) -> Path:
        """The version's files on this machine."""

    @abstractmethod
    def _commit(self, pub: Publication, stage: str, parents, config, flow_run_id) -> None:
        """Number the staged version, place and catalog it; set `pub.ref`."""

    @abstractmethod
    def adopt(self, src: Path) -> DatasetRef:
        """Import a version directory another store published (its lineage.json inside)."""

    @abstractmethod
    def gc(self, min_age_s: float = 0.0) -> builtins.list[Path]: ...

    # ----------------------------------------------------------------- reads
    def resolve(self, ref: str | DatasetRef) -> DatasetRef:
        """Pin a reference to a concrete version (latest when none is given)."""
        try:
            ref = DatasetRef.parse(ref) if isinstance(ref, str) else ref
        except ValueError as e:
            raise StoreError(str(e)) from e
        versions = self.versions(ref.name)
        if not versions:
            raise StoreError(f"unknown dataset {ref.name!r} in store {self.root}")
        if ref.version is None:
            return DatasetRef(name=ref.name, version=versions[-1])
        if ref.version not in versions:
            raise StoreError(
                f"unknown version {ref} (known: {', '.join(f'v{v}' for v in versions)})"
            )
        return ref

    def require(self, ref: str | DatasetRef, kind: str, what: str | None = None) -> LineageRecord:
        """The version's record, or StoreError "X is a <kind>, not a <what>" when its kind
        differs."""
        rec = self.lineage(ref)
        if rec.kind != kind:
            raise StoreError(f"{rec.ref} is a {rec.kind}, not a {what or kind}")
        return rec

    def ancestry(self, ref: str | DatasetRef) -> dict[str, Any]:
        """Nested tree: {record, parents: [tree...]} down to source files; a parent this store does
        not hold (an imported version's, see `adopt`) is {record: None, ref}."""
        rec = self.lineage(ref)
        return {
            "record": rec,
            "parents": [
                self.ancestry(p) if self.holds(p) else {"record": None, "ref": p, "parents": []}
                for p in rec.parents
            ],
        }

    def holds(self, ref: DatasetRef) -> bool:
        return ref.version in self.versions(ref.name)

    def open_dataset(self, ref: str | DatasetRef):
        """Load a dataset version with LeRobot (read-only use)."""
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        rec = self.require(ref, "dataset")
        return LeRobotDataset(repo_id=f"insight/{rec.ref.name}", root=self.path(rec.ref))

    # ---------------------------------------------------------------- writes
    @contextmanager
    def publish(
        self,
        name: str,
        *,
        kind: str = "dataset",
        stage: str,
        parents: Sequence[DatasetRef | str] = (),
        config: Any = None,
        flow_run_id: str | None = None,
    ) -> Iterator[Publication]:
        """Write a new version atomically: yield a staging dir, then the backend commits it."""
        if kind not in KINDS:
            raise StoreError(f"unknown kind {kind!r}; expected one of {KINDS}")
        try:
            check_name(name)
        except ValueError as e:
            raise StoreError(str(e)) from None
        parent_refs = [self.resolve(p) for p in parents]
        self.ensure_writable()
        staging = self._staging_dir()
        staging.mkdir(parents=True)
        pub = Publication(self, name, kind, staging)
        try:
            yield pub
            self._commit(pub, stage, parent_refs, config, flow_run_id or self.flow_run_id)
        finally:
            shutil.rmtree(staging, ignore_errors=True)

    def _staging_dir(self) -> Path:
        return self.layout.staging / f"{os.getpid()}-{uuid.uuid4().hex[:12]}"

    def _next_ref(self, name: str, kind: str) -> DatasetRef:
        """`name`'s next version; a name holds one kind of thing (publishing a checkpoint under a
        dataset's name fails)."""
        existing = self.versions(name)
        if existing:
            other = self.lineage(DatasetRef(name=name, version=existing[-1])).kind
            if other != kind:
                raise StoreError(f"name {name!r} already holds {other}s, not {kind}s")
        return DatasetRef(name=name, version=(existing[-1] if existing else 0) + 1)

    @staticmethod
    def _count(pub: Publication) -> None:
        if pub.kind == "dataset" and (pub.path / "meta" / "info.json").is_file():
            info = json.loads((pub.path / "meta" / "info.json").read_text())
            pub.num_episodes = pub.num_episodes or int(info.get("total_episodes", 0))
            pub.num_frames = pub.num_frames or int(info.get("total_frames", 0))

    @staticmethod
    def _record(
        pub: Publication, ref: DatasetRef, stage, parents, config, flow_run_id, content_hash: str
    ) -> LineageRecord:
        return LineageRecord(
            ref=ref,
            kind=pub.kind,
            parents=parents,
            sources=pub.sources,
            stage=stage,
            flow_run_id=flow_run_id,
            code_version=code_version(),
            config_hash=config_hash(config) if config is not None else "none",
            content_hash=content_hash,
            created=datetime.now(UTC),
            num_episodes=pub.num_episodes,
            num_frames=pub.num_frames,
            extra=pub.extra,
        )
