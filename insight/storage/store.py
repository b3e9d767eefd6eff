"""A versioned store of LeRobot datasets, checkpoints and reports.

Layout under the store root::

    catalog.sqlite                 one row per published version (the catalog)
    <kind>s/<name>/v<N>/           immutable version directory (+ lineage.json)
    staging/<pid>-<uuid>/          versions being written; never visible in the catalog
    locks/<name>.lock              one writer per name at a time

A version is written into staging, then renamed into place and recorded in the catalog while
the name's lock is held, so a crash leaves no half version visible and concurrent publishers of
one name get successive versions.
"""

from __future__ import annotations

import json
import os
import shutil
import sqlite3
import time
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from filelock import FileLock, Timeout

from insight import PROJECT_ROOT
from insight.config import config_hash
from insight.schemas import DatasetRef, LineageRecord, SourceFile
from insight.schemas.dataset import check_name
from insight.storage.card import write_dataset_card
from insight.storage.hashing import code_version, tree_sha256

KINDS = ("dataset", "checkpoint", "report")
DEFAULT_ROOT = PROJECT_ROOT / ".insight" / "store"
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
        self.ref: DatasetRef | None = None  # set once published


class Store:
    def __new__(cls, root: str | Path | None = None) -> Store:
        """An `s3://` root (or the local cache dir of one) opens an object-store-backed store."""
        from insight.storage.remote import RemoteStore, is_remote

        remote = cls is Store and is_remote(root or os.environ.get("INSIGHT_HOME"))
        return super().__new__(RemoteStore if remote else cls)

    def __init__(self, root: str | Path | None = None) -> None:
        root = root or os.environ.get("INSIGHT_HOME") or DEFAULT_ROOT
        self.root = Path(root).expanduser().resolve()
        existing = next(p for p in (self.root, *self.root.parents) if p.exists())
        if not existing.is_dir():
            raise StoreError(
                f"store root {self.root} is not a directory"
                if existing == self.root
                else f"store root {self.root} is not writable: {existing} is a file"
            )

    # ----------------------------------------------------------------- setup
    def ensure_writable(self) -> None:
        """Create the store's layout and catalog, or raise StoreError saying why it cannot be written."""
        try:
            for sub in ("staging", "locks"):
                (self.root / sub).mkdir(parents=True, exist_ok=True)
            probe = (
                self.root / "staging" / f".probe-{os.getpid()}-{uuid.uuid4().hex[:12]}"
            )  # one per thread
            probe.touch()
            probe.unlink()
        except OSError as e:
            raise StoreError(f"store root {self.root} is not writable: {e.strerror or e}") from e
        with self._db() as db:
            db.execute(
                """CREATE TABLE IF NOT EXISTS versions (
                    name TEXT NOT NULL, version INTEGER NOT NULL, kind TEXT NOT NULL,
                    path TEXT NOT NULL, created TEXT NOT NULL, stage TEXT NOT NULL,
                    content_hash TEXT NOT NULL, num_episodes INTEGER, num_frames INTEGER,
                    lineage TEXT NOT NULL, PRIMARY KEY (name, version))"""
            )

    @contextmanager
    def _db(self) -> Iterator[sqlite3.Connection]:
        db = sqlite3.connect(self.root / "catalog.sqlite", timeout=60)
        try:
            with db:
                yield db
        finally:
            db.close()

    def _has_catalog(self) -> bool:
        return (self.root / "catalog.sqlite").is_file()

    # ----------------------------------------------------------------- reads
    def list(self, kind: str | None = None) -> list[LineageRecord]:
        if not self._has_catalog():
            return []
        q = "SELECT lineage FROM versions"
        args: tuple = ()
        if kind:
            q += " WHERE kind = ?"
            args = (kind,)
        with self._db() as db:
            rows = db.execute(q + " ORDER BY name, version", args).fetchall()
        return [LineageRecord.model_validate_json(r[0]) for r in rows]

    def versions(self, name: str) -> list[int]:
        if not self._has_catalog():
            return []
        with self._db() as db:
            rows = db.execute(
                "SELECT version FROM versions WHERE name = ? ORDER BY version", (name,)
            ).fetchall()
        return [r[0] for r in rows]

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

    def lineage(self, ref: str | DatasetRef) -> LineageRecord:
        ref = self.resolve(ref)
        with self._db() as db:
            row = db.execute(
                "SELECT lineage FROM versions WHERE name = ? AND version = ?",
                (ref.name, ref.version),
            ).fetchone()
        return LineageRecord.model_validate_json(row[0])

    def path(self, ref: str | DatasetRef) -> Path:
        rec = self.lineage(ref)
        return self._version_dir(rec.kind, rec.ref.name, rec.ref.version)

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

        rec = self.lineage(ref)
        if rec.kind != "dataset":
            raise StoreError(f"{rec.ref} is a {rec.kind}, not a dataset")
        return LeRobotDataset(repo_id=f"insight/{rec.ref.name}", root=self.path(rec.ref))

    def _version_dir(self, kind: str, name: str, version: int) -> Path:
        return self.root / f"{kind}s" / name / f"v{version}"

    # ---------------------------------------------------------------- writes
    @contextmanager
    def publish(
        self,
        name: str,
        *,
        kind: str = "dataset",
        stage: str,
        parents: list[DatasetRef | str] = (),
        config: Any = None,
        flow_run_id: str | None = None,
    ) -> Iterator[Publication]:
        """Write a new version atomically: yield a staging dir, then rename and catalog it."""
        if kind not in KINDS:
            raise StoreError(f"unknown kind {kind!r}; expected one of {KINDS}")
        try:
            check_name(name)
        except ValueError as e:
            raise StoreError(str(e)) from None
        parent_refs = [self.resolve(p) for p in parents]
        self.ensure_writable()
        staging = self.root / "staging" / f"{os.getpid()}-{uuid.uuid4().hex[:12]}"
        staging.mkdir(parents=True)
        pub = Publication(self, name, kind, staging)
        try:
            yield pub
            self._commit(pub, stage, parent_refs, config, flow_run_id or _current_flow_run_id())
        finally:
            shutil.rmtree(staging, ignore_errors=True)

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

    def _commit(self, pub, stage, parents, config, flow_run_id) -> None:
        self._count(pub)
        content_hash = tree_sha256(pub.path)
        lock = FileLock(self.root / "locks" / f"{pub.name}.lock")
        try:
            lock.acquire(timeout=LOCK_TIMEOUT_S)
        except Timeout as e:
            raise StoreError(
                f"timed out after {LOCK_TIMEOUT_S:.0f}s waiting for the lock on {pub.name!r}"
            ) from e
        try:
            existing = self.versions(pub.name)
            if existing:
                other = self.lineage(DatasetRef(name=pub.name, version=existing[-1])).kind
                if other != pub.kind:
                    raise StoreError(f"name {pub.name!r} already holds {other}s, not {pub.kind}s")
            version = (existing[-1] if existing else 0) + 1
            ref = DatasetRef(name=pub.name, version=version)
            record = self._record(pub, ref, stage, parents, config, flow_run_id, content_hash)
            (pub.path / "lineage.json").write_text(record.model_dump_json(indent=2))
            if pub.kind == "dataset":
                write_dataset_card(pub.path, record)
            self._place(pub.path, record)
            pub.ref = ref
        finally:
            lock.release()

    def adopt(self, src: Path) -> DatasetRef:
        """Import a version directory published by another store (its `lineage.json` inside) under
        the same NAME@vN, record unchanged: the way a shipped base travels. The same version already
        here with the same content is a no-op; with other content it is an error (nothing written)."""
        try:
            rec = LineageRecord.model_validate_json((src / "lineage.json").read_text())
        except (OSError, ValueError) as e:
            raise StoreError(f"{src}: not a store version directory (lineage.json: {e})") from None
        if tree_sha256(src) != rec.content_hash:
            raise StoreError(f"{src}: content does not match the content hash in its lineage.json")
        self.ensure_writable()
        with FileLock(self.root / "locks" / f"{rec.ref.name}.lock").acquire(timeout=LOCK_TIMEOUT_S):
            if rec.ref.version in self.versions(rec.ref.name):
                here = self.lineage(rec.ref)
                if here.content_hash != rec.content_hash or here.kind != rec.kind:
                    raise StoreError(
                        f"{rec.ref} is already in store {self.root} with other content"
                    )
                return rec.ref
            staging = self.root / "staging" / f"{os.getpid()}-{uuid.uuid4().hex[:12]}"
            try:
                shutil.copytree(src, staging)
                self._place(staging, rec)
            finally:
                shutil.rmtree(staging, ignore_errors=True)
        return rec.ref

    def _place(self, staging: Path, rec: LineageRecord) -> None:
        """Rename a written version into place and catalog it (the caller holds the name's lock)."""
        final = self._version_dir(rec.kind, rec.ref.name, rec.ref.version)
        if final.exists():  # left by a crash between rename and catalog insert
            shutil.rmtree(final)
        final.parent.mkdir(parents=True, exist_ok=True)
        os.replace(staging, final)
        with self._db() as db:
            db.execute(
                "INSERT INTO versions VALUES (?,?,?,?,?,?,?,?,?,?)",
                (
                    rec.ref.name,
                    rec.ref.version,
                    rec.kind,
                    str(final.relative_to(self.root)),
                    rec.created.isoformat(),
                    rec.stage,
                    rec.content_hash,
                    rec.num_episodes,
                    rec.num_frames,
                    rec.model_dump_json(),
                ),
            )

    def gc(self, min_age_s: float = 0.0) -> list[Path]:
        """Remove staging dirs whose writer is gone, and version dirs the catalog never recorded."""
        self.ensure_writable()
        removed: list[Path] = []
        staging = self.root / "staging"
        if staging.is_dir():
            for d in staging.iterdir():
                pid = d.name.split("-", 1)[0]
                alive = pid.isdigit() and pid_alive(int(pid)) and int(pid) != 0
                if d.is_dir() and not alive and time.time() - d.stat().st_mtime >= min_age_s:
                    shutil.rmtree(d, ignore_errors=True)
                    removed.append(d)
        known = {(r.kind, r.ref.name, r.ref.version) for r in self.list()}
        for kind in KINDS:
            for vdir in (self.root / f"{kind}s").glob("*/v*"):
                v = vdir.name[1:]
                if v.isdigit() and (kind, vdir.parent.name, int(v)) not in known:
                    lock = FileLock(self.root / "locks" / f"{vdir.parent.name}.lock")
                    with lock.acquire(timeout=LOCK_TIMEOUT_S):
                        if (kind, vdir.parent.name, int(v)) not in {
                            (r.kind, r.ref.name, r.ref.version) for r in self.list()
                        }:
                            shutil.rmtree(vdir, ignore_errors=True)
                            removed.append(vdir)
        return removed


def _current_flow_run_id() -> str | None:
    try:
        from prefect.runtime import flow_run

        rid = flow_run.get_id()
        return str(rid) if rid else None
    except Exception:  # noqa: BLE001 - outside Prefect there is simply no run id
        return None
