"""Prefect flow `ingest`: one cached, retriable task per MCAP file, then one publishing task.

The decode task is keyed by the file's content (its path is excluded from the key), the profile and
the code version, so re-running on the same recordings — even moved ones — skips decoding. Bad files
fail their own task (not retried: bad input is not transient) and are listed in the run's
`ingest-<dataset>` table artifact; the good ones still publish.
"""

from __future__ import annotations

import sys
from pathlib import Path

from prefect import flow, get_run_logger, task
from prefect.artifacts import create_table_artifact
from prefect.cache_policies import INPUTS, TASK_SOURCE

from insight.ingest.cache import (
    FileManifest,
    cache_dir,
    decode_cached,
    decode_version,
    source_files,
)
from insight.ingest.pipeline import (
    IngestReport,
    collect_inputs,
    plan,
    progress_bar,
    publish,
    refusal,
)
from insight.ingest.profile import Profile, load_profile
from insight.orchestration.artifacts import artifact_key, publish_lineage_artifact
from insight.orchestration.options import task_options
from insight.orchestration.progress import ProgressLog
from insight.orchestration.runs import current_flow_run_id
from insight.orchestration.task_runners import task_runner_scope
from insight.schemas import SourceFile
from insight.schemas.dataset import check_name
from insight.storage import open_store


@task(name="decode-mcap", task_run_name="decode {path.name}")
def decode_task(
    path: Path,
    sources: list[SourceFile],
    profile: Profile,
    fps: int,
    task_text: str | None,
    cache_root: Path,
    version: str,
) -> FileManifest:
    return decode_cached(
        path, profile, fps=fps, task=task_text, root=cache_root, version=version, sources=sources
    )


@task(name="publish-dataset")
def publish_task(
    store_root: Path, report: IngestReport, profile: Profile, keep: list[FileManifest]
) -> IngestReport:
    st = open_store(store_root, flow_run_id=current_flow_run_id())
    published = publish(st, report, profile, keep)
    if published.ref:
        publish_lineage_artifact(st.lineage(published.ref))
    return published


def _manifest(
    f: Path, fut, decode, prof: Profile, fps: int, task: str | None, root: Path, version: str
) -> FileManifest | str:
    """The file's manifest, or its error message when its task failed."""
    fut.wait()
    state = fut.state
    if not state.is_completed():
        err = str(state.result(raise_on_failure=False))
        get_run_logger().warning("skipping %s: %s", f.name, err)
        return err
    m = state.result()
    if not Path(m.cache_path).is_file():  # the cache entry was removed since: decode again
        m = decode.with_options(refresh_cache=True)(
            f, source_files(f, prof), prof, fps, task, cache_dir(root), version
        )
    return m.model_copy(update={"path": str(f), "decoded": m.decoded and state.name != "Cached"})


@flow(name="ingest", log_prints=True)
def ingest(
    inputs: list[str],
    dataset: str,
    profile: str = "insight",
    fps: int | None = None,
    strict: bool = False,
    task: str | None = None,
    store: str | None = None,
    runner: str = "default",
) -> IngestReport:
    """Ingest MCAP files / directories into a new version of `dataset` (see insight.ingest).

    Args:
        inputs: MCAP files and/or directories of them (paths on the machine that runs the flow).
        dataset: Dataset name to publish a new version of.
        profile: Topic-mapping profile: a name in configs/ingest or a YAML path.
        fps: Dataset fps (default: the profile's).
        strict: Fail the run if any file is bad (default: skip bad files).
        task: Task instruction for every file (overrides the profile's).
        store: Store root or s3:// URL (default: $INSIGHT_HOME or .insight/store).
        runner: Task runner preset for the per-file decode tasks (configs/runner, e.g. dask-2).
    """
    log = get_run_logger()
    st = open_store(store, flow_run_id=current_flow_run_id())
    check_name(dataset)
    st.ensure_writable()  # before the decode cache is written under it
    prof = load_profile(profile)
    fps = fps or prof.fps
    files = collect_inputs(inputs)
    version = decode_version(prof, fps, task)
    opts = task_options(st.root, cache_policy=(INPUTS - "path" - "cache_root") + TASK_SOURCE)
    decode = decode_task.with_options(**opts)
    results: list[FileManifest | str] = []
    with task_runner_scope(runner), progress_bar(sys.stderr.isatty()) as bar:
        futures = [
            decode.submit(f, source_files(f, prof), prof, fps, task, cache_dir(st.root), version)
            for f in files
        ]
        tid = bar.add_task("decoding files", total=len(files)) if bar else None
        progress = ProgressLog(log, "decoded files", len(files))
        for f, fut in zip(files, futures, strict=True):
            results.append(_manifest(f, fut, decode, prof, fps, task, st.root, version))
            progress.advance()
            if bar is not None and tid is not None:
                bar.advance(tid)
    report, keep = plan(dataset, prof, fps, files, results)
    failure = refusal(report, keep, strict)
    if failure is None:
        report = publish_task.with_options(**task_options(st.root, cache=False))(
            st.root, report, prof, keep
        )
    create_table_artifact(
        key=artifact_key("ingest", dataset),
        table=report.rows(),
        description=f"ingest {dataset}: per-file outcome ({report.ref or 'nothing published'})",
    )
    if failure is not None:
        raise failure
    log.info(
        "published %s: %d episode(s), %d frame(s), %d bad file(s)",
        report.ref,
        report.count("decoded", "cached"),
        report.num_frames,
        report.count("failed", "rejected"),
    )
    return report
