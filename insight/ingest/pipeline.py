"""Ingest as plain functions: decode each file (cached), then publish one dataset version.

The Prefect flow (`insight.flows.ingest`) runs the same two steps as tasks. A bad file is reported
and left out before anything is written, so a version never holds half a file; `strict` turns any
bad file into a failed run, and a run with no good file publishes nothing.
"""

from __future__ import annotations

import contextlib
import os
from collections import Counter
from collections.abc import Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Literal

from pydantic import BaseModel
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from insight.ingest.cache import FileManifest, cache_dir, decode_cached, decode_version
from insight.ingest.errors import IngestError, IngestFailed
from insight.ingest.profile import Profile, load_profile
from insight.ingest.writer import write_dataset
from insight.schemas.dataset import check_name
from insight.storage import Store, open_store

STAGE = "ingest"


class FileOutcome(BaseModel):
    path: str
    status: Literal["decoded", "cached", "failed", "rejected"]
    frames: int = 0
    episode_index: int | None = None
    error: str | None = None


class IngestReport(BaseModel):
    dataset: str
    ref: str | None = None  # the published version, None when nothing was published
    profile: str
    fps: int
    files: list[FileOutcome]

    def count(self, *status: str) -> int:
        return sum(f.status in status for f in self.files)

    @property
    def num_frames(self) -> int:
        return sum(f.frames for f in self.files if f.episode_index is not None)

    def rows(self) -> list[dict[str, str]]:
        """Per-file outcome table (CLI and Prefect artifact)."""
        return [
            {
                "file": Path(f.path).name,
                "outcome": f.status,
                "frames": str(f.frames),
                "episode": "-" if f.episode_index is None else str(f.episode_index),
                "error": f.error or "",
            }
            for f in self.files
        ]


def collect_inputs(inputs: Sequence[str | Path]) -> list[Path]:
    """Files as given, directories expanded to their *.mcap files (recursively, sorted)."""
    files: list[Path] = []
    for item in inputs:
        p = Path(item).expanduser()
        if p.is_dir():
            found = sorted(p.rglob("*.mcap"))
            if not found:
                raise FileNotFoundError(f"no .mcap files in directory {p}")
            files += found
        elif p.is_file():
            files.append(p)
        else:
            raise FileNotFoundError(f"no such file or directory: {p}")
    if not files:
        raise ValueError("no input files given")
    return list(dict.fromkeys(f.resolve() for f in files))


def _camera_groups(manifests: list[FileManifest]) -> tuple[list[FileManifest], dict[str, str]]:
    """One dataset has one feature set: keep the most common camera layout, reject the others."""
    sig = [tuple(sorted((n, tuple(hw)) for n, hw in m.cameras.items())) for m in manifests]
    best = Counter(sig).most_common(1)[0][0]
    keep = [m for m, s in zip(manifests, sig, strict=True) if s == best]
    layout = ", ".join(f"{n} {h}x{w}" for n, (h, w) in best) or "no cameras"
    rejected = {
        m.path: f"camera layout {', '.join(f'{n} {h}x{w}' for n, (h, w) in s) or 'no cameras'} "
        f"differs from the batch ({layout}); ingest it into another dataset"
        for m, s in zip(manifests, sig, strict=True)
        if s != best
    }
    return keep, rejected


def plan(
    dataset: str, profile: Profile, fps: int, files: list[Path], results: list[FileManifest | str]
) -> tuple[IngestReport, list[FileManifest]]:
    """Per-file outcomes (a str result is that file's error) and the manifests to write, in
    order."""
    good = [r for r in results if isinstance(r, FileManifest)]
    keep, rejected = _camera_groups(good) if good else ([], {})
    outcomes = []
    for f, r in zip(files, results, strict=True):
        if isinstance(r, str):
            outcomes.append(FileOutcome(path=str(f), status="failed", error=r))
        elif r.path in rejected:
            outcomes.append(
                FileOutcome(path=str(f), status="rejected", frames=r.frames, error=rejected[r.path])
            )
        else:
            outcomes.append(
                FileOutcome(
                    path=str(f), status="decoded" if r.decoded else "cached", frames=r.frames
                )
            )
    return IngestReport(dataset=dataset, profile=profile.name, fps=fps, files=outcomes), keep


def refusal(report: IngestReport, keep: list[FileManifest], strict: bool) -> IngestFailed | None:
    """Why this run must not publish, if it must not."""
    bad = report.count("failed", "rejected")
    first = next((o.error for o in report.files if o.error), None)
    if strict and bad:
        return IngestFailed(
            f"--strict: {bad} of {len(report.files)} file(s) bad, nothing published; "
            f"first: {first}",
            report,
        )
    if not keep:
        return IngestFailed(
            f"no good file among {len(report.files)}, nothing published; first: {first}", report
        )
    return None


def publish(
    store: Store,
    report: IngestReport,
    profile: Profile,
    keep: list[FileManifest],
    progress: Progress | None = None,
) -> IngestReport:
    """Write the kept episodes as one new version; returns the report with the ref and episodes."""
    on_episode = None
    if progress is not None:
        bar, task_id = progress, progress.add_task("writing episodes", total=len(keep))

        def on_episode(_: int) -> None:
            bar.advance(task_id)

    config = {"profile": profile.model_dump(mode="json"), "fps": report.fps}
    with store.publish(report.dataset, kind="dataset", stage=STAGE, config=config) as pub:
        pub.path.rmdir()  # lerobot creates the dataset root itself
        write_dataset(
            pub.path,
            f"insight/{report.dataset}",
            report.fps,
            keep,
            on_episode=on_episode,
        )
        pub.sources = [s for m in keep for s in m.sources]
        pub.extra = {
            "profile": profile.name,
            "episodes": [
                {
                    "episode_index": i,
                    "source": m.sources[0].path,
                    "sha256": m.sources[0].sha256,
                    "frames": m.frames,
                    "frame_offset": m.frame_offset,
                    "start_ns": m.start_ns,
                    "task": m.task,
                }
                for i, m in enumerate(keep)
            ],
            "rejected": [
                {"path": o.path, "outcome": o.status, "error": o.error}
                for o in report.files
                if o.error
            ],
        }
    index = {m.path: i for i, m in enumerate(keep)}
    files = [o.model_copy(update={"episode_index": index.get(o.path)}) for o in report.files]
    return report.model_copy(update={"ref": str(pub.ref), "files": files})


@contextlib.contextmanager
def progress_bar(enabled: bool) -> Iterator[Progress | None]:
    if not enabled:
        yield None
        return
    with Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        transient=False,
    ) as bar:
        yield bar


def ingest_files(
    inputs: Sequence[str | Path],
    dataset: str,
    *,
    store: Store | str | Path | None = None,
    profile: str | Path = "insight",
    fps: int | None = None,
    strict: bool = False,
    task: str | None = None,
    show_progress: bool = False,
) -> IngestReport:
    """Ingest MCAP files (or directories of them) into a new version of `dataset`."""
    store = store if isinstance(store, Store) else open_store(store)
    check_name(dataset)
    store.ensure_writable()  # before the decode cache is written under it
    prof = load_profile(profile)
    fps = fps or prof.fps
    files = collect_inputs(inputs)
    version = decode_version(prof, fps, task)

    def decode(f: Path) -> FileManifest | str:
        try:
            return decode_cached(
                f, prof, fps=fps, task=task, root=cache_dir(store.root), version=version
            )
        except IngestError as e:
            return str(e)

    results: list[FileManifest | str] = []
    with progress_bar(show_progress) as bar:
        tid = bar.add_task("decoding files", total=len(files)) if bar else None
        # MCAP parsing holds the GIL, video encoding releases it: one file's parse runs beside
        # another's encode
        with ThreadPoolExecutor(os.cpu_count() or 1) as pool:
            for r in pool.map(decode, files):
                results.append(r)
                if bar is not None and tid is not None:
                    bar.advance(tid)
        report, keep = plan(dataset, prof, fps, files, results)
        if err := refusal(report, keep, strict):
            raise err
        return publish(store, report, prof, keep, bar)
