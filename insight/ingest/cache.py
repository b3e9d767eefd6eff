"""Per-file episode cache under `<store>/cache/ingest/`: decode a recording (and encode its
videos) once, reuse it on re-runs.

The key is the content of the recording (and its sidecar), not its path, plus the code version, the
decoding settings and lerobot's video encoder settings, so a moved file is still a hit and any
change to how it is read or encoded is a miss. An entry holds the episode's state and action and
each camera's encoded video with its image stats (`insight.ingest.media`), not the frames: writing
them out cost as much as parsing the file, and only the encoder needed them.
"""

from __future__ import annotations

import hashlib
import logging
import os
import threading
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ValidationError

from insight.ingest.decode import decode_file
from insight.ingest.media import CameraMedia, camera_media, encoder_settings
from insight.ingest.profile import Profile
from insight.ingest.stats import STAT_KEYS
from insight.schemas import SourceFile
from insight.storage.hashing import cache_version, file_sha256
from insight.storage.layout import StoreLayout
from insight.storage.store import pid_alive

log = logging.getLogger(__name__)


class FileManifest(BaseModel):
    """What a decoded file left in the cache (small: safe as a persisted Prefect result)."""

    path: str
    sources: list[SourceFile]  # the recording first, then its sidecar if any
    cache_path: str
    frames: int
    task: str
    cameras: dict[str, list[int]]  # name -> [height, width]
    frame_offset: int
    start_ns: int
    decoded: bool  # False when this call found the episode already cached


def cache_dir(store_root: Path) -> Path:
    return StoreLayout(Path(store_root)).ingest_cache


def source_files(path: Path, profile: Profile) -> list[SourceFile]:
    files = [path] + [
        path.with_name(s.sidecar.format(stem=path.stem)) for s in profile.instruction if s.sidecar
    ]
    return [SourceFile(path=str(f.resolve()), sha256=file_sha256(f)) for f in files if f.is_file()]


def decode_version(profile: Profile, fps: int, task: str | None) -> str:
    return cache_version(profile, {"fps": fps, "task": task, "video": encoder_settings()})


def decode_cached(
    path: Path,
    profile: Profile,
    *,
    fps: int,
    task: str | None,
    root: Path,
    version: str,
    sources: list[SourceFile] | None = None,
) -> FileManifest:
    """Decode `path` into the cache unless an entry for the same content and settings exists.

    Both files of an entry are written to a temporary name and renamed, the manifest last; an
    entry a crash left unreadable is decoded again (and overwritten)."""
    sources = sources or source_files(path, profile)
    key = hashlib.sha256("|".join([*(s.sha256 for s in sources), version]).encode()).hexdigest()[
        :32
    ]
    npz, meta = root / f"{key}.npz", root / f"{key}.json"
    if (m := _read_entry(npz, meta)) is not None:
        return m.model_copy(update={"path": str(path), "sources": sources, "decoded": False})
    ep = decode_file(path, profile, fps=fps, task=task)
    media = {n: camera_media(im, fps) for n, im in ep.images.items()}
    root.mkdir(parents=True, exist_ok=True)
    tmp = npz.with_suffix(f".{_writer_id()}.tmp.npz")
    arrays: dict[str, np.ndarray] = {
        "state": ep.state,
        "action": ep.action,
        **{f"video.{n}": np.frombuffer(c.video, np.uint8) for n, c in media.items()},
        **{f"stats.{n}.{k}": v for n, c in media.items() for k, v in c.stats.items()},
    }
    np.savez(tmp, **arrays)  # type: ignore[arg-type]  # numpy's stub
    os.replace(tmp, npz)
    m = FileManifest(
        path=str(path),
        sources=sources,
        cache_path=str(npz),
        frames=ep.num_frames,
        task=ep.task,
        cameras={n: list(im.shape[1:3]) for n, im in ep.images.items()},
        frame_offset=ep.frame_offset,
        start_ns=int(ep.clock_ns[0]),
        decoded=True,
    )
    tmp_meta = meta.with_suffix(f".{_writer_id()}.tmp.json")
    tmp_meta.write_text(m.model_dump_json())
    os.replace(tmp_meta, meta)
    return m


def _writer_id() -> str:
    """pid.thread: files of one content decoded by two threads at once never share a temporary name
    (prune_cache reads the pid before the first dot after the key)."""
    return f"{os.getpid()}.{threading.get_native_id()}"


def _read_entry(npz: Path, meta: Path) -> FileManifest | None:
    """The entry's manifest, or None when it is missing or was left broken (logged)."""
    if not (npz.is_file() and meta.is_file()):
        return None
    try:
        return FileManifest.model_validate_json(meta.read_bytes())
    except (OSError, ValidationError) as e:
        log.warning(
            "ingest cache entry %s is unreadable (%s); decoding again",
            meta.name,
            str(e).splitlines()[0],
        )
        return None


def prune_cache(store_root: Path) -> list[Path]:
    """Remove what a crashed decode left: temporary files of dead processes, an `.npz` without its
    manifest, and unreadable manifests (with their `.npz`). Returns the removed paths."""
    root = cache_dir(store_root)
    removed: list[Path] = []
    for f in sorted(root.glob("*.tmp.*")) if root.is_dir() else []:
        pid = f.name.split(".")[1]
        if not (pid.isdigit() and pid_alive(int(pid))):
            f.unlink(missing_ok=True)
            removed.append(f)
    for npz in sorted(root.glob("*.npz")) if root.is_dir() else []:
        if ".tmp." in npz.name:
            continue
        meta = npz.with_suffix(".json")
        if _read_entry(npz, meta) is None:
            for f in (npz, meta):
                if f.exists():
                    f.unlink()
                    removed.append(f)
    return removed


def load_columns(m: FileManifest) -> tuple[np.ndarray, np.ndarray]:
    """The cached episode's (state, action)."""
    with np.load(m.cache_path) as z:
        return z["state"], z["action"]


def load_media(m: FileManifest) -> dict[str, CameraMedia]:
    """Each camera's cached mp4 and image stats."""
    with np.load(m.cache_path) as z:
        return {
            n: CameraMedia(
                z[f"video.{n}"].tobytes(),
                {k: z[f"stats.{n}.{k}"] for k in STAT_KEYS},
            )
            for n in m.cameras
        }
