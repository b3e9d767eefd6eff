"""Prefect flow `segment`: plan once per instruction, one cached task per episode, one publish.

The episode task is keyed on the episode's content hash, the method, the prompt version, the
plan, the VLM config and `cache_version(config)`; the dataset path and episode index are left
out of the key, so the same demo in another version of a dataset is not segmented twice.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from lerobot.datasets.lerobot_dataset import LeRobotDataset
from prefect import flow, get_run_logger, task
from prefect.artifacts import create_markdown_artifact
from prefect.cache_policies import INPUTS, TASK_SOURCE

from insight.orchestration.artifacts import artifact_key, publish_lineage_artifact
from insight.orchestration.options import task_options
from insight.orchestration.progress import ProgressLog
from insight.orchestration.runs import current_flow_run_id
from insight.orchestration.task_runners import task_runner_scope
from insight.schemas import Primitive
from insight.schemas.dataset import check_name
from insight.segmentation.api import Planning, publish_segmented, segment_episode
from insight.segmentation.config import SegmentConfig, load_config
from insight.segmentation.episodes import decode_episode, episode_hash, read_episodes
from insight.segmentation.models import EpisodeSegmentation
from insight.storage import open_store
from insight.storage.hashing import cache_version
from insight.vlm import load_vlm_preset, make_vlm


def _open(path: str):
    return LeRobotDataset(repo_id="insight/source", root=path)


def _vlm(vlm_config: dict, store_root: str):
    return make_vlm(vlm_config, store=Path(store_root), flow_run_id=current_flow_run_id())


@task(name="segment-episode", task_run_name="segment episode {episode_index}")
def segment_episode_task(
    source_path: str,
    episode_index: int,
    episode_sha: str,
    method: Literal["aligner", "vlm"],
    prompt_version: str,
    plan: list[Primitive],
    cfg: SegmentConfig,
    vlm_config: dict,
    store_root: str,
    version: str,
) -> EpisodeSegmentation:
    """Segment one episode (episode_sha/prompt_version/version only key the cache)."""
    ds = _open(source_path)
    (ep,) = read_episodes(ds, [episode_index])
    vlm = frames = None
    if method == "vlm":
        vlm = _vlm(vlm_config, store_root)
        frames = decode_episode(ds, ep, cfg.vlm.camera)
    return segment_episode(ep, plan, method, cfg, vlm=vlm, frames=frames)


@flow(name="segment", log_prints=True)
def segment(
    source: str,
    out: str,
    method: Literal["aligner", "vlm"] = "aligner",
    keep_whole: bool = False,
    preset: str = "default",
    vlm: str = "sim",
    store: str | None = None,
    runner: str = "default",
) -> str:
    """Segment dataset `source` into primitive episodes published as `out`.

    Args:
        source: Source dataset NAME or NAME@vN (ingest output).
        out: Name of the segmented dataset to publish.
        method: aligner (DP on the plan, no per-demo VLM call) or vlm (the paper's).
        keep_whole: Also keep each whole demo as an episode.
        preset: Segmentation preset (configs/segmentation).
        vlm: VLM preset for the plan and the vlm method (configs/vlm).
        store: Store root or s3:// URL (default: $INSIGHT_HOME or .insight/store).
        runner: Task runner preset for the per-episode tasks (configs/runner, e.g. dask-2).
    """
    log = get_run_logger()
    check_name(out)
    st = open_store(store, flow_run_id=current_flow_run_id())
    cfg = load_config(preset)
    vlm_config = load_vlm_preset(vlm).model_dump(mode="json")
    ref = st.resolve(source)
    path = str(st.path(ref))
    ds = _open(path)
    model = _vlm(vlm_config, str(st.root))
    planning = Planning(model, cfg, st.root, salt=f"{vlm}|{model.model}")
    opts = task_options(
        st.root,
        cache_policy=(INPUTS - "source_path" - "episode_index" - "store_root") + TASK_SOURCE,
    )
    run = segment_episode_task.with_options(**opts)
    version = cache_version(cfg, vlm_config)
    episodes = read_episodes(ds)
    with task_runner_scope(runner):
        futures = [
            run.submit(
                source_path=path,
                episode_index=ep.index,
                episode_sha=episode_hash(ds, ep),
                method=method,
                prompt_version=cfg.prompt_version,
                plan=planning.primitives(ep.instruction),
                cfg=cfg,
                vlm_config=vlm_config,
                store_root=str(st.root),
                version=version,
            )
            for ep in episodes
        ]
        progress = ProgressLog(log, "segmented demos", len(episodes))
        results = []
        for ep, f in zip(episodes, futures, strict=True):
            results.append(f.result().model_copy(update={"episode_index": ep.index}))
            progress.advance()
    publish = task(name="publish-segments")(publish_segmented).with_options(
        **task_options(st.root, cache=False, retries=0)
    )
    new = publish(st, ref, out, ds, results, cfg, planning, keep_whole=keep_whole)
    rec = st.lineage(new)
    publish_lineage_artifact(rec)
    lint = rec.extra.get("lint", [])
    create_markdown_artifact(
        key=artifact_key("segment-lint", out),
        markdown="\n".join(
            f"- **{f['kind']}**: `{f['labels'][0]}` ~ `{f['labels'][1]}` ({f['detail']})"
            for f in lint
        )
        or "no findings",
        description=f"label lint of {new}",
    )
    log.info(
        "published %s: %d segments from %d demos (%s); plan VLM calls %d, per-demo calls %d",
        new,
        rec.extra["segments"],
        len(results),
        method,
        planning.cache.calls,
        rec.extra["vlm_calls"]["per_demo"],
    )
    return str(new)
