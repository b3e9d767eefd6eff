"""Prefect flow `bootstrap`: a skill's base policy from scratch, and the check that names it.

Scripted demos of the skill's base tasks are recorded as MCAP, ingested, segmented into
primitives and trained on, publishing `<base_task>-primitives` and its `-policy` (the names the
flywheel looks for). `require_base` is what the flywheel runs first: a missing base is a one-line
error naming the deployment or command that builds it.
"""

from __future__ import annotations

import json
from pathlib import Path

from prefect import flow, get_run_logger, task
from pydantic import BaseModel

from insight import PROJECT_ROOT
from insight.acquisition.skill import SkillConfig, load_skill
from insight.orchestration.options import task_options
from insight.orchestration.runs import current_flow_run_id
from insight.robots.config import camera_size, is_sim, load_robot_config
from insight.sim.recording import RecordingSummary, record_demos
from insight.storage import Store, StoreError, open_store
from insight.storage.hashing import cache_version


class BaseManifest(BaseModel):
    dataset: str  # NAME@vN of the primitive dataset
    checkpoint: str  # NAME@vN of the policy trained on it


#: bases shipped with the project (`scripts/ship_base.sh` builds one): a store bundle per skill
SHIPPED_DIR = PROJECT_ROOT / "assets" / "bases"


def shipped_base(skill: str) -> Path | None:
    """The shipped bundle for `skill`'s base, if the project ships one."""
    path = SHIPPED_DIR / skill
    return path if (path / "base.json").is_file() else None


def import_shipped_base(st: Store, skill: str) -> BaseManifest:
    """Adopt the shipped base of `skill` into `st` (kept if already there) and name its versions."""
    from insight.storage.bundle import import_bundle

    path = shipped_base(skill)
    if path is None:
        raise StoreError(
            f"no shipped base for skill {skill!r} (looked for {SHIPPED_DIR / skill / 'base.json'})"
        )
    manifest = BaseManifest.model_validate_json((path / "base.json").read_text())
    imported = {str(r) for r in import_bundle(st, path)}
    missing = {manifest.dataset, manifest.checkpoint} - imported
    if missing:
        raise StoreError(
            f"{path / 'base.json'} names {', '.join(sorted(missing))}, "
            "which the bundle does not hold"
        )
    return manifest


def how_to_build(cfg: SkillConfig) -> str:
    if cfg.base_dataset_name.endswith("-primitives"):
        return (
            f"run the 'bootstrap/{cfg.name}' deployment (insight up) "
            f"or `insight demo --skill {cfg.name}`"
        )
    producer = cfg.base_dataset_name.removesuffix("-train")
    return f"run the 'flywheel/{producer}' deployment or `insight flywheel {producer}` first"


def require_base(
    st: Store, cfg: SkillConfig, checkpoint: str | None = None, base: str | None = None
) -> tuple[str, str | None]:
    """(checkpoint, base dataset) pinned to versions; the dataset only when the skill acquires."""
    wanted = [(checkpoint, cfg.base_checkpoint_name)] + (
        [(base, cfg.base_dataset_name)] if cfg.acquire else []
    )
    for given, default in wanted:
        if given is None and not st.versions(default):
            raise StoreError(
                f"skill {cfg.name!r} builds on {default!r}, which is not in store {st.root}: "
                f"{how_to_build(cfg)}"
            )
    ck = str(st.resolve(checkpoint or cfg.base_checkpoint_name))
    robot = load_robot_config(cfg.robot)
    camera = camera_size(robot) if is_sim(robot) else None  # a real arm's: checked on connect
    for p in st.lineage(ck).parents:  # its training data, where this store has it
        if camera and p.version in st.versions(p.name) and st.lineage(p).kind == "dataset":
            _check_frame_size(st, str(p), camera, cfg.robot, f"checkpoint {ck} was trained on")
    if not cfg.acquire:
        return ck, None
    base_ds = str(st.resolve(base or cfg.base_dataset_name))
    if camera:
        what = f"base dataset {base_ds} (where acquired episodes merge) has"
        _check_frame_size(st, base_ds, camera, cfg.robot, what)
    return ck, base_ds


def _check_frame_size(
    st: Store, dataset: str, camera: tuple[int, int], robot: str, what: str
) -> None:
    """A simulated robot must render at the frame size of the data: the policy was trained on it
    and acquired gap episodes are merged into it. Checked before the first trial (a mismatch
    failed when publishing, after the last)."""
    width, height = camera
    info = json.loads((st.path(dataset) / "meta" / "info.json").read_text())
    for key, ft in info["features"].items():
        if ft["dtype"] in ("video", "image") and tuple(ft["shape"][:2]) != (height, width):
            h, w = ft["shape"][:2]
            raise StoreError(
                f"{what} {w}x{h} {key} frames ({dataset}), but robot {robot!r} renders "
                f"{width}x{height}: use a robot config with that camera or record the base at "
                "the robot's size"
            )


@task(name="record-demos", task_run_name="record {episodes} {task_name} demos on {robot}")
def record_task(
    task_name: str,
    episodes: int,
    out: str,
    seed: int,
    version: str,
    robot: str = "sim",
    width: int = 64,
    height: int = 64,
) -> RecordingSummary:
    return record_demos(
        task_name, episodes, Path(out), seed=seed, robot=robot, width=width, height=height
    )


def demo_robot(cfg: SkillConfig) -> tuple[str, int, int]:
    """(sim robot.type, camera width, height) the skill's robot preset records its demos with."""
    from insight.robots.config import camera_size, is_sim, load_robot_config

    robot = load_robot_config(cfg.robot)
    if not is_sim(robot):
        raise ValueError(
            f"skill {cfg.name!r} runs on robot {cfg.robot!r} (type {robot.get('type')!r}): "
            "scripted demos need a sim robot; record demos on it with `insight robot record`"
        )
    width, height = camera_size(robot)
    return str(robot["type"]), width, height


@flow(name="bootstrap", log_prints=True)
def bootstrap(
    skill: str,
    demos: int = 50,
    train_steps: int = 8000,
    store: str | None = None,
    workdir: str | None = None,
) -> BaseManifest:
    """Build the skill's base: scripted demos of its base tasks -> ingest -> segment -> train.

    Args:
        skill: Skill preset (configs/skills) whose base to build.
        demos: Scripted demos recorded per base task.
        train_steps: Training steps of the base policy.
        store: Store root or s3:// URL (default: $INSIGHT_HOME or .insight/store).
        workdir: Directory for the recorded MCAP demos (default: the store's
            `recordings/<skill>/`, where the demo dataset's lineage points; a fixed folder also
            keeps the record task's cache key fixed, so a retried bootstrap does not re-record).
    """
    from insight.flows.ingest import ingest
    from insight.flows.segment import segment
    from insight.flows.train import train_flow

    log = get_run_logger()
    st = open_store(store, flow_run_id=current_flow_run_id())
    cfg = load_skill(skill)
    if not cfg.base_dataset_name.endswith("-primitives"):
        raise ValueError(
            f"skill {skill!r} builds on {cfg.base_dataset_name!r}, "
            f"not on demos: {how_to_build(cfg)}"
        )
    robot, width, height = demo_robot(cfg)
    work = Path(workdir) if workdir else st.layout.recordings / cfg.name
    record = record_task.with_options(**task_options(st.root))
    files: list[str] = []
    for base_task in cfg.base_tasks:  # e.g. top and side bottle grasps: one demo set each
        args: dict = dict(
            task_name=base_task,
            episodes=demos,
            out=str(work / f"{base_task}-mcap"),
            seed=0,
            version=cache_version(),
            robot=robot,
            width=width,
            height=height,
        )
        rec = record(**args)
        if not all(Path(f).is_file() for f in rec.files):  # cached, but its files were removed
            rec = record.with_options(refresh_cache=True)(**args)
        log.info(
            "recorded %d %s demos on %s (%d scripted failures dropped) in %s",
            rec.kept,
            base_task,
            robot,
            rec.failed,
            rec.out,
        )
        files += rec.files  # not the folder: it may hold a larger earlier recording's files
    demo_set = cfg.base_dataset_name.removesuffix("-primitives") + "-demos"
    ingest(files, demo_set, store=str(st.root))
    prims = segment(demo_set, cfg.base_dataset_name, store=str(st.root))
    ckpt = train_flow(prims, steps=train_steps, out=cfg.base_checkpoint_name, store=str(st.root))
    return BaseManifest(dataset=prims, checkpoint=ckpt)
