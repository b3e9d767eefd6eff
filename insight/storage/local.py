"""A store in a local directory: versions as folders, a sqlite catalog, a file lock per name.

A version is written into staging, then renamed into place and recorded in the catalog while
the name's lock is held. Layout: `insight.storage.layout`.
"""

from __future__ import annotations

import builtins
import os
import shutil
import sqlite3
import time
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from filelock import FileLock, Timeout

from insight.schemas import DatasetRef, LineageRecord
from insight.storage.card import write_dataset_card
from insight.storage.hashing import tree_sha256
from insight.storage.layout import KINDS
from insight.storage.store import LOCK_TIMEOUT_S, Publication, Store, StoreError, pid_alive


class LocalStore(Store):
    def __init__(self, root: str | Path, *, flow_run_id: str | None = None) -> None:
        path = Path(root).expanduser().resolve()
        existing = next(p for p in (path, *path.parents) if p.exists())
        if not existing.is_dir():
            raise StoreError(
                f"store root {path} is not a directory"
                if existing == path
                else f"store root {path} is not writable: {existing} is a file"
            )
        super().__init__(path, flow_run_id=flow_run_id)

    # ----------------------------------------------------------------- setup
    def ensure_writable(self) -> None:
        """Create the store's layout and catalog, or raise StoreError saying why it cannot be
        written."""
        try:
            for sub in (self.layout.staging, self.layout.locks):
                sub.mkdir(parents=True, exist_ok=True)
            probe = self.layout.staging / f".probe-{os.getpid()}-{uuid.uuid4().hex[:12]}"
            probe.touch()  # one per thread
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
        db = sqlite3.connect(self.layout.catalog, timeout=60)
        try:
            with db:
                yield db
        finally:
            db.close()

    def _has_catalog(self) -> bool:
        return self.layout.catalog.is_file()

    def _lock(self, name: str) -> FileLock:
        return FileLock(self.layout.lock(name))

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

    def versions(self, name: str) -> builtins.list[int]:
        if not self._has_catalog():
            return []
        with self._db() as db:
            rows = db.execute(
                "SELECT version FROM versions WHERE name = ? ORDER BY version", (name,)
            ).fetchall()
        return [r[0] for r in rows]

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
        return self.layout.version_dir(rec.kind, rec.ref.name, rec.ref.number)

    # ---------------------------------------------------------------- writes
    def _commit(self, pub: Publication, stage, parents, config, flow_run_id) -> None:
        self._count(pub)
        content_hash = tree_sha256(pub.path)
        lock = self._lock(pub.name)
        try:
            lock.acquire(timeout=LOCK_TIMEOUT_S)
        except Timeout as e:
            raise StoreError(
                f"timed out after {LOCK_TIMEOUT_S:.0f}s waiting for the lock on {pub.name!r}"
            ) from e
        try:
            ref = self._next_ref(pub.name, pub.kind)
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
        the same NAME@vN, record unchanged: the way a shipped base travels. The same version
        already here with the same content is a no-op; with other content it is an error
        (nothing written)."""
        try:
            rec = LineageRecord.model_validate_json((src / "lineage.json").read_text())
        except (OSError, ValueError) as e:
            raise StoreError(f"{src}: not a store version directory (lineage.json: {e})") from None
        if tree_sha256(src) != rec.content_hash:
            raise StoreError(f"{src}: content does not match the content hash in its lineage.json")
        self.ensure_writable()
        with self._lock(rec.ref.name).acquire(timeout=LOCK_TIMEOUT_S):
            if rec.ref.version in self.versions(rec.ref.name):
                here = self.lineage(rec.ref)
                if here.content_hash != rec.content_hash or here.kind != rec.kind:
                    raise StoreError(
                        f"{rec.ref} is already in store {self.root} with other content"
                    )
                return rec.ref
            staging = self._staging_dir()
            try:
                shutil.copytree(src, staging)
                self._place(staging, rec)
            finally:
                shutil.rmtree(staging, ignore_errors=True)
        return rec.ref

    def _place(self, staging: Path, rec: LineageRecord) -> None:
        """Rename a written version into place and catalog it (the caller holds the name's lock)."""
        final = self.layout.version_dir(rec.kind, rec.ref.name, rec.ref.number)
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

    def gc(self, min_age_s: float = 0.0) -> builtins.list[Path]:
        """Remove staging dirs whose writer is gone, and version dirs the catalog never recorded."""
        self.ensure_writable()
        removed: list[Path] = []
        staging = self.layout.staging
        if staging.is_dir():
            for d in staging.iterdir():
                pid = d.name.split("-", 1)[0]
                alive = pid.isdigit() and pid_alive(int(pid)) and int(pid) != 0
                if d.is_dir() and not alive and time.time() - d.stat().st_mtime >= min_age_s:
                    shutil.rmtree(d, ignore_errors=True)
                    removed.append(d)
        known = {(r.kind, r.ref.name, r.ref.version) for r in self.list()}
        for kind in KINDS:
            for vdir in self.layout.kind_dir(kind).glob("*/v*"):
                v = vdir.name[1:]
                if v.isdigit() and (kind, vdir.parent.name, int(v)) not in known:
                    with self._lock(vdir.parent.name).acquire(timeout=LOCK_TIMEOUT_S):
                        if (kind, vdir.parent.name, int(v)) not in {
                            (r.kind, r.ref.name, r.ref.version) for r in self.list()
                        }:
                            shutil.rmtree(vdir, ignore_errors=True)
                            removed.append(vdir)
        return removed
