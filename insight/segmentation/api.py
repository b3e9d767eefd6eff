"""Segment a stored demo dataset into a primitive-labeled dataset (plain functions)."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from insight.schemas import HOME_STEP, DatasetRef, Primitive, TaskSpec
from insight.schemas.dataset import check_name
from insight.segmentation.aligner import align
from insight.segmentation.captions import compute_captions, gripper_transitions
from insight.segmentation.config import SegmentConfig, load_config
from insight.segmentation.episodes import SourceEpisode, decode_episode, read_episodes
from insight.segmentation.lint import LabelLintError, format_findings, lint_labels
from insight.segmentation.models import EpisodeSegmentation, check_contiguous
from insight.segmentation.plan import PlanCache, Planner, Vocabulary, plan_primitives, task_specs
from insight.segmentation.vlm_align import align_with_vlm
from insight.segmentation.writer import write_segmented
from insight.storage.layout import StoreLayout

log = logging.getLogger(__name__)

Method = Literal["aligner", "vlm"]
STAGE = "segment"


def segment_episode(
    ep: SourceEpisode,
    plan: list[Primitive],
    method: Method,
    cfg: SegmentConfig,
    *,
    vlm=None,
    frames=None,
) -> EpisodeSegmentation:
    """Contiguous primitive segments of one demo. `vlm`/`frames` are used by method "vlm"."""
    captions = compute_captions(ep.state, cfg.captions)
    events = gripper_transitions(ep.action[:, 6], cfg.captions)
    if method == "aligner":
        res = align(
            plan, captions, events, cfg.aligner, episode_index=ep.index, instruction=ep.instruction
        )
    elif method == "vlm":
        if vlm is None:
            raise ValueError("method 'vlm' needs a VLM")
        res = align_with_vlm(
            vlm,
            plan,
            captions,
            events,
            frames,
            cfg,
            episode_index=ep.index,
            instruction=ep.instruction,
        )
    else:
        raise ValueError(f"unknown segmentation method {method!r} (known: aligner, vlm)")
    check_contiguous(res.segments, len(ep))
    if res.merged:
        log.warning("episode %d: merged plan primitives without motion: %s", ep.index, res.merged)
    return res


@dataclass
class Planning:
    """Plans for a run: cached per instruction, signatures resolved, vocabulary growing."""

    vlm: Planner
    cfg: SegmentConfig
    store_root: Path | None = None
    salt: str = ""
    specs: list[TaskSpec] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.cfg.use_task_specs and not self.specs:
            self.specs = task_specs()
        base = StoreLayout(self.store_root).segmentation if self.store_root else None
        self.vocabulary = Vocabulary(
            self.cfg.example_primitives, self.specs, base / "vocabulary.json" if base else None
        )
        self.cache = PlanCache(
            base / "plans" if base else None, salt=f"{self.cfg.prompt_version}|{self.salt}"
        )
        self.plans: dict[str, list[str]] = {}

    def primitives(self, instruction: str) -> list[Primitive]:
        plan = self.cache.get(self.vlm, instruction, self.cfg.example_primitives)
        self.plans[instruction] = plan.primitive_sequence
        return plan_primitives(plan, instruction, self.vocabulary, self.specs)


def lint_or_fail(labels: list[str], cfg: SegmentConfig) -> list[dict]:
    """Run the label lint; warn, or raise when `lint.fail` is set. Returns findings as dicts."""
    findings = lint_labels(labels, cfg.lint)
    if findings:
        text = format_findings(findings)
        if cfg.lint.fail:
            raise LabelLintError(
                f"label lint failed: {text.splitlines()[0]} (+{len(findings) - 1} more)"
            )
        log.warning("label lint:\n%s", text)
    return [f.model_dump() for f in findings]


def segment_dataset(
    store,
    source: str | DatasetRef,
    out: str,
    *,
    method: Method = "aligner",
    vlm=None,
    config: SegmentConfig | None = None,
    keep_whole: bool = False,
) -> DatasetRef:
    """Segment every episode of `source` and publish the result as a new version of `out`."""
    check_name(out)
    cfg = config or load_config()
    if vlm is None:
        raise ValueError("segmentation needs a VLM for the plan (see configs/vlm)")
    ref = store.resolve(source)
    ds = store.open_dataset(ref)
    planning = Planning(vlm, cfg, store.root, salt=getattr(vlm, "backend", type(vlm).__name__))
    results = []
    for ep in read_episodes(ds):
        plan = planning.primitives(ep.instruction)
        frames = decode_episode(ds, ep, cfg.vlm.camera) if method == "vlm" else None
        results.append(segment_episode(ep, plan, method, cfg, vlm=vlm, frames=frames))
    return publish_segmented(store, ref, out, ds, results, cfg, planning, keep_whole=keep_whole)


def publish_segmented(
    store,
    ref: DatasetRef,
    out: str,
    ds,
    results: list[EpisodeSegmentation],
    cfg: SegmentConfig,
    planning: Planning,
    *,
    keep_whole: bool,
) -> DatasetRef:
    """Lint the labels, write the dataset and publish it (lineage parent = the source)."""
    labels = sorted({s.label for r in results for s in r.segments} - {HOME_STEP})  # as written
    findings = lint_or_fail(labels, cfg)
    method = results[0].method if results else "aligner"
    with store.publish(out, stage=STAGE, parents=[ref], config=cfg) as pub:
        pub.path.rmdir()  # LeRobot creates its root itself
        records = write_segmented(
            ds, results, pub.path, keep_whole=keep_whole, repo_id=f"insight/{out}"
        )
        pub.extra = {
            "method": method,
            "prompt_version": cfg.prompt_version,
            "plans": planning.plans,
            "vocabulary_added": planning.vocabulary.added,
            "labels": labels,
            "lint": findings,
            "segments": len([r for r in records if r.kind == "segment"]),
            "whole_episodes": len([r for r in records if r.kind == "whole"]),
            "merged": {str(r.episode_index): r.merged for r in results if r.merged},
            "vlm_calls": {
                "plan": planning.cache.calls,
                "per_demo": sum(r.vlm_calls for r in results),
            },
            "provenance": "meta/insight_segments.json",
        }
    return pub.ref
