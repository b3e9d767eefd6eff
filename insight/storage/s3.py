"""The versioned store on an S3-compatible object store, with a local cache of what is read.

Layout under `s3://<bucket>/<prefix>/`::

    objects/<upload-id>/...        a version's files, uploaded before it has a number
    catalog/<name>/v<N>.json       the version: lineage record + where its files are

Publishing uploads the files under a fresh upload id, then creates `catalog/<name>/v<N>.json` with
a conditional put (`If-None-Match: *`): S3 creates the object only if no object has that key, so of
two publishers racing for vN exactly one wins; the other gets 412, re-reads the catalog and tries
vN+1. No lock object is needed, and readers see a version only once its manifest exists (the files
are already complete by then). Objects under `objects/` that no manifest names are left by crashed
publishers and never read.

Everything local lives in a cache dir (`INSIGHT_CACHE`, insight.settings; default
~/.cache/insight, then `s3/<bucket>/<prefix>`): downloaded versions (immutable, so cached for
good), staging, trial buffers, decode caches, VLM ledgers and Prefect results. A `remote.json`
marker in it records the URL, so tasks that are handed the cache dir as their store root reopen
the same remote store.

The endpoint and credentials come from boto3's usual sources (`AWS_ENDPOINT_URL`, `AWS_*`).
"""

from __future__ import annotations

import builtins
import json
import logging
import os
import shutil
import uuid
from functools import cached_property
from pathlib import Path
from typing import Any

from botocore.exceptions import ClientError

from insight.schemas import DatasetRef, LineageRecord
from insight.settings import settings
from insight.storage.hashing import tree_sha256
from insight.storage.store import Publication, Store, StoreError

log = logging.getLogger(__name__)

SCHEME = "s3://"
MARKER = "remote.json"
MAX_PUBLISH_ATTEMPTS = 50


def is_remote(root: str | Path | None) -> bool:
    """True for an `s3://` URL or the local cache dir of one."""
    if root is None:
        return False
    return str(root).startswith(SCHEME) or (Path(root).expanduser() / MARKER).is_file()


def cache_root(url: str) -> Path:
    base = Path(settings().cache_dir).expanduser()
    return (base / "s3" / url[len(SCHEME) :].strip("/")).resolve()


class S3Store(Store):
    def __init__(self, root: str | Path, *, flow_run_id: str | None = None) -> None:
        root = str(root)
        url = (
            root
            if root.startswith(SCHEME)
            else json.loads((Path(root).expanduser() / MARKER).read_text())["url"]
        )
        self.url = url.rstrip("/")
        bucket, _, prefix = self.url[len(SCHEME) :].partition("/")
        self.bucket: str = bucket
        self.prefix = f"{prefix.strip('/')}/" if prefix.strip("/") else ""
        super().__init__(cache_root(self.url), flow_run_id=flow_run_id)
        self.root.mkdir(parents=True, exist_ok=True)
        (self.root / MARKER).write_text(json.dumps({"url": self.url}))

    @cached_property
    def _s3(self):
        import boto3  # heavy: ~150 ms, only for s3:// stores (storage loads for every command)

        return boto3.client("s3")

    def _key(self, *parts: str) -> str:
        return self.prefix + "/".join(parts)

    def _keys(self, prefix: str) -> list[str]:
        out: list[str] = []
        try:
            for page in self._s3.get_paginator("list_objects_v2").paginate(
                Bucket=self.bucket, Prefix=prefix
            ):
                out += [o["Key"] for o in page.get("Contents", [])]
        except ClientError as e:
            raise StoreError(
                f"cannot list {SCHEME}{self.bucket}/{prefix}: {e.response['Error']['Message']}"
            ) from e
        return out

    # ----------------------------------------------------------------- reads
    def _manifest(self, name: str, version: int) -> dict[str, Any]:
        """A version's manifest; immutable once created, so cached locally after the first read."""
        local = self.root / "catalog" / name / f"v{version}.json"
        if not local.is_file():
            body = self._s3.get_object(
                Bucket=self.bucket, Key=self._key("catalog", name, f"v{version}.json")
            )
            local.parent.mkdir(parents=True, exist_ok=True)
            tmp = local.with_suffix(f".{uuid.uuid4().hex[:8]}.tmp")
            tmp.write_bytes(body["Body"].read())
            os.replace(tmp, local)
        return json.loads(local.read_text())

    def versions(self, name: str) -> list[int]:
        stems = (k.rsplit("/", 1)[-1] for k in self._keys(self._key("catalog", name) + "/"))
        return sorted(
            int(s[1:-5])
            for s in stems
            if s.startswith("v") and s.endswith(".json") and s[1:-5].isdigit()
        )

    def list(self, kind: str | None = None) -> list[LineageRecord]:
        recs = []
        for key in self._keys(self._key("catalog") + "/"):
            name, stem = key[len(self._key("catalog")) + 1 :].rsplit("/", 1)
            rec = LineageRecord.model_validate(self._manifest(name, int(stem[1:-5]))["record"])
            if kind is None or rec.kind == kind:
                recs.append(rec)
        return sorted(recs, key=lambda r: (r.ref.name, r.ref.version))

    def lineage(self, ref: str | DatasetRef) -> LineageRecord:
        ref = self.resolve(ref)
        return LineageRecord.model_validate(self._manifest(ref.name, ref.number)["record"])

    def path(self, ref: str | DatasetRef) -> Path:
        """The version's files in the local cache, downloaded on first use (atomically)."""
        rec = self.lineage(ref)
        final = self.layout.version_dir(rec.kind, rec.ref.name, rec.ref.number)
        if final.is_dir():
            return final
        manifest = self._manifest(rec.ref.name, rec.ref.number)
        tmp = self.layout.staging / f"download-{uuid.uuid4().hex[:12]}"
        try:
            for rel in manifest["files"]:
                dst = tmp / rel
                dst.parent.mkdir(parents=True, exist_ok=True)
                try:
                    self._s3.download_file(self.bucket, f"{manifest['objects']}/{rel}", str(dst))
                except ClientError as e:
                    raise StoreError(
                        f"cannot download {rel} of {rec.ref} from {self.url}: "
                        f"{e.response['Error'].get('Message') or e}"
                    ) from e
            (tmp / "lineage.json").write_text(rec.model_dump_json(indent=2))
            final.parent.mkdir(parents=True, exist_ok=True)
            try:
                os.replace(tmp, final)
            except OSError:  # another reader finished first; its copy is identical
                if not final.is_dir():
                    raise
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return final

    # ---------------------------------------------------------------- writes
    def ensure_writable(self) -> None:
        """Uploads are staged in the local cache; the bucket's own errors surface on upload."""
        try:
            self.layout.staging.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise StoreError(f"cache dir {self.root} is not writable: {e.strerror or e}") from e

    def claim(self, name: str, version: int, manifest: dict[str, Any]) -> bool:
        """Create `catalog/<name>/v<version>.json` unless it exists; False when another
        publisher has it."""
        try:
            self._s3.put_object(
                Bucket=self.bucket,
                Key=self._key("catalog", name, f"v{version}.json"),
                Body=json.dumps(manifest).encode(),
                IfNoneMatch="*",
                ContentType="application/json",
            )
        except ClientError as e:
            # 412: the key exists; 409: a concurrent conditional put on the key is in flight
            if e.response.get("ResponseMetadata", {}).get("HTTPStatusCode") in (409, 412):
                return False
            raise StoreError(
                f"cannot write the catalog of {name!r}: {e.response['Error']['Message']}"
            ) from e
        return True

    def adopt(self, src: Path) -> DatasetRef:
        raise StoreError(
            f"importing {src} into an object store is not supported: import it into a local "
            f"store (--store DIR), which publishes as usual"
        )

    def _commit(self, pub: Publication, stage, parents, config, flow_run_id) -> None:
        self._count(pub)
        content_hash = tree_sha256(pub.path)
        objects = self._key("objects", uuid.uuid4().hex)
        files = sorted(
            p.relative_to(pub.path).as_posix() for p in pub.path.rglob("*") if p.is_file()
        )
        for rel in files:
            self._s3.upload_file(str(pub.path / rel), self.bucket, f"{objects}/{rel}")
        for _ in range(MAX_PUBLISH_ATTEMPTS):
            ref = self._next_ref(pub.name, pub.kind)
            record = self._record(pub, ref, stage, parents, config, flow_run_id, content_hash)
            if self.claim(
                pub.name,
                ref.number,
                {"record": record.model_dump(mode="json"), "objects": objects, "files": files},
            ):
                pub.ref = ref
                return
            log.info("%s was taken by another publisher; retrying as the next version", ref)
        raise StoreError(
            f"gave up publishing {pub.name!r} after {MAX_PUBLISH_ATTEMPTS} conflicting attempts"
        )

    def gc(self, min_age_s: float = 0.0) -> builtins.list[Path]:
        raise StoreError(
            f"gc is not implemented for remote stores ({self.url}); unreferenced uploads "
            f"under {self.prefix}objects/ are harmless"
        )
