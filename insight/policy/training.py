"""Train a steerable policy with LeRobot's policy, processor, optimizer and checkpoint utilities.

Written here only what LeRobot lacks: the progress channel as the 8th action dimension and
primitive-label prompts (the dataset's task string is the label). Runs live in
`<store>/runs/<out>-<key>/` (LeRobot's `checkpoints/<step>/` layout) so a crashed run resumes;
the final weights are published as a `checkpoint` version.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import shutil
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import torch
from lerobot.common.train_utils import (
    get_step_checkpoint_dir,
    load_training_state,
    save_checkpoint,
    update_last_checkpoint,
)
from lerobot.configs.default import DatasetConfig, PeftConfig
from lerobot.configs.train import TrainPipelineConfig
from lerobot.datasets import EpisodeAwareSampler, compute_sampler_state
from lerobot.optim.factory import make_optimizer_and_scheduler
from lerobot.policies.factory import make_pre_post_processors
from lerobot.utils.constants import CHECKPOINTS_DIR, LAST_CHECKPOINT_LINK
from lerobot.utils.random_utils import set_seed
from lerobot.utils.utils import cycle

from insight.config import config_hash
from insight.policy import build
from insight.policy.data import (
    ProgressChunks,
    action_progress_stats,
    open_meta,
    policy_features,
    vocabulary,
)
from insight.policy.presets import PolicyPreset, load_policy_preset
from insight.schemas import DatasetRef
from insight.schemas.dataset import check_name, slug
from insight.storage import Store, open_store

log = logging.getLogger(__name__)

META_FILE = "insight_policy.json"  # what the runner needs beside LeRobot's files


@dataclasses.dataclass(frozen=True)
class StepStatus:
    """Where a run stands after an update: what a progress line or a test needs."""

    step: int
    steps: int  # the run's last step
    loss: float
    start_step: int  # where this process started (a resumed run starts past 0)
    elapsed_s: float  # since this process started stepping

    def line(self) -> str:
        """'step 350/2000: loss 0.3466, 0.27 s/step, ETA 7 min' (the pace of this process so
        far)."""
        per = self.elapsed_s / max(self.step - self.start_step, 1)
        left = (self.steps - self.step) * per
        eta = f"{left / 60:.0f} min" if left >= 90 else f"{left:.0f} s"
        return f"step {self.step}/{self.steps}: loss {self.loss:.4f}, {per:.2f} s/step, ETA {eta}"


StepHook = Callable[[StepStatus], None]


@dataclasses.dataclass
class Session:
    """A run set up and ready to step: what `train` loops over (and benchmarks/train_speed.py
    times)."""

    preset: PolicyPreset
    steps: int
    step: int
    root: Path
    parents: list[DatasetRef]
    out: str
    init_dir: Path | None
    run_dir: Path
    cfg: Any
    tcfg: TrainPipelineConfig
    policy: torch.nn.Module
    pre: Any
    post: Any
    optimizer: torch.optim.Optimizer
    scheduler: Any
    data: ProgressChunks
    loader: torch.utils.data.DataLoader


def prepare(
    dataset: str | Path,
    preset: str | PolicyPreset = "cpu-small",
    *,
    steps: int | None = None,
    resume: bool = False,
    init_from: str | Path | None = None,
    out: str | None = None,
    store: Store | None = None,
    seed: int | None = None,
    lr: float | None = None,
) -> Session:
    """Build the policy, processors, optimizer and data loader of a run (see `train`)."""
    store = store or open_store()
    preset = load_policy_preset(preset) if isinstance(preset, str) else preset
    if seed is not None:
        preset = preset.model_copy(update={"train": preset.train.model_copy(update={"seed": seed})})
    steps = steps or preset.train.steps
    root, parents, data_name = _resolve_dataset(store, dataset)
    init_dir = resolve_checkpoint(store, init_from) if init_from else None
    out = check_name(out or f"{data_name}-policy")  # before anything is written under runs/<out>-*
    run_key = config_hash(
        {
            "data": [str(p) for p in parents] or str(root),
            "preset": preset,
            "steps": steps,
            "init": str(init_dir),
            **({"lr": lr} if lr is not None else {}),
        }
    )
    run_dir = store.layout.runs / f"{out}-{run_key}"
    last = run_dir / CHECKPOINTS_DIR / LAST_CHECKPOINT_LINK
    if not resume and run_dir.exists():
        shutil.rmtree(run_dir)
    resuming = resume and last.is_dir()

    set_seed(preset.train.seed)
    meta = open_meta(root)
    inputs, outputs = policy_features(meta, preset.train.image_size)
    stats = action_progress_stats(meta.stats)
    start_dir = last / build.PRETRAINED_DIR if resuming else init_dir
    if start_dir is not None:
        policy, cfg = build.load_checkpoint_policy(
            start_dir, trainable=True, device=preset.train.device
        )
        _check_features(cfg, inputs, outputs, start_dir)
        if preset.peft and not getattr(cfg, "use_peft", False):  # LoRA on top of full weights
            cfg.pretrained_path = str(start_dir)
            policy = policy.wrap_with_peft(peft_cli_overrides=dict(preset.peft))
    else:
        cfg = build.policy_config(preset, inputs, outputs, store.layout.cache)
        policy = build.build_policy(preset, cfg)
    pre, post = make_pre_post_processors(cfg, dataset_stats=stats)
    data = ProgressChunks(root, int(getattr(cfg, "chunk_size", 1)), preset.train.image_size)

    tcfg = _pipeline_config(preset, cfg, root, run_dir, steps, lr)
    optimizer, scheduler = make_optimizer_and_scheduler(tcfg, policy)
    step = 0
    if resuming:
        step, optimizer, scheduler = load_training_state(last.resolve(), optimizer, scheduler)
        log.info("resuming %s at step %d", run_dir.name, step)

    sampler = EpisodeAwareSampler(
        data.meta.episodes["dataset_from_index"],
        data.meta.episodes["dataset_to_index"],
        shuffle=True,
        seed=preset.train.seed,
    )
    if step:
        sampler.load_state_dict(compute_sampler_state(step, len(sampler), tcfg.batch_size, 1))
    # own generator: creating the loader iterator must not draw from the (restored) global RNG
    loader = torch.utils.data.DataLoader(
        data,
        batch_size=tcfg.batch_size,
        sampler=sampler,
        num_workers=0,
        generator=torch.Generator().manual_seed(preset.train.seed),
    )
    return Session(
        preset,
        steps,
        step,
        root,
        parents,
        out,
        init_dir,
        run_dir,
        cfg,
        tcfg,
        policy,
        pre,
        post,
        optimizer,
        scheduler,
        data,
        loader,
    )


def update(s: Session, batch: dict) -> torch.Tensor:
    """One optimizer step on a preprocessed batch; returns the loss."""
    loss, _ = s.policy.forward(batch)
    loss.backward()
    torch.nn.utils.clip_grad_norm_(s.policy.parameters(), s.tcfg.optimizer.grad_clip_norm)
    s.optimizer.step()
    s.optimizer.zero_grad()
    if s.scheduler is not None:
        s.scheduler.step()
    return loss


def train(
    dataset: str | Path,
    preset: str | PolicyPreset = "cpu-small",
    *,
    steps: int | None = None,
    resume: bool = False,
    init_from: str | Path | None = None,
    out: str | None = None,
    store: Store | None = None,
    on_step: StepHook | None = None,
    seed: int | None = None,
    lr: float | None = None,
) -> Path:
    """Train `preset` on a segmented dataset (`NAME@vN` in the store, or a dataset dir).

    `init_from` (a checkpoint ref or dir) starts from those weights (its LoRA adapter for LoRA
    presets) instead of the preset's init; `resume` continues this run's last checkpoint.
    `on_step(StepStatus)` is called after every update. `seed` replaces the preset's training
    seed (initialisation, sampling order, augmentation): the spread over seeds is how much of a
    figure is the data and how much the draw. `lr` replaces the peak learning rate of the
    policy's optimizer and schedule for this run only (its saved config keeps its own): a
    retrain from a checkpoint may take smaller steps than training from scratch. Returns the
    published checkpoint dir.
    """
    store = store or open_store()
    s = prepare(
        dataset,
        preset,
        steps=steps,
        resume=resume,
        init_from=init_from,
        out=out,
        store=store,
        seed=seed,
        lr=lr,
    )
    batches = cycle(s.loader)
    s.policy.train()
    loss_value, t0, start_step = float("nan"), time.perf_counter(), s.step
    while s.step < s.steps:
        loss = update(s, s.pre(next(batches)))
        s.step += 1
        loss_value = float(loss.item())
        if s.step % s.preset.train.save_freq == 0 or s.step == s.steps:
            _save(
                s.run_dir,
                s.tcfg,
                s.step,
                s.steps,
                s.policy,
                s.optimizer,
                s.scheduler,
                s.pre,
                s.post,
                s.cfg,
            )
        if on_step is not None:
            on_step(StepStatus(s.step, s.steps, loss_value, start_step, time.perf_counter() - t0))
    step_s = (time.perf_counter() - t0) / max(s.step - start_step, 1)

    last = s.run_dir / CHECKPOINTS_DIR / LAST_CHECKPOINT_LINK
    with store.publish(
        s.out,
        kind="checkpoint",
        stage="train",
        parents=s.parents,
        config=s.preset.model_dump(mode="json"),
    ) as pub:
        shutil.copytree(last.resolve() / build.PRETRAINED_DIR, pub.path / build.PRETRAINED_DIR)
        info = {
            "preset": s.preset.name,
            "steps": s.step,
            "seed": s.preset.train.seed,
            **({"lr": lr} if lr is not None else {}),
            "final_loss": loss_value,
            "step_s": step_s,
            "dataset": [str(p) for p in s.parents] or str(s.root),
            "vocabulary": vocabulary(s.data.meta),
            "image_size": s.preset.train.image_size,
            "init_from": str(s.init_dir) if s.init_dir else None,
        }
        (pub.path / META_FILE).write_text(json.dumps(info, indent=2))
        pub.extra.update(info)
    return store.path(pub.ref)


def _save(run_dir, tcfg, step, steps, policy, optimizer, scheduler, pre, post, cfg) -> None:
    ckpt = get_step_checkpoint_dir(run_dir, steps, step)
    save_checkpoint(
        ckpt,
        step,
        tcfg,
        policy,
        optimizer,
        scheduler,
        pre,
        post,
        num_processes=1,
        batch_size=tcfg.batch_size,
    )
    build.save_backbone(cfg, ckpt / build.PRETRAINED_DIR)
    update_last_checkpoint(ckpt)


def _pipeline_config(
    preset: PolicyPreset, cfg, root: Path, run_dir: Path, steps: int, lr: float | None = None
) -> TrainPipelineConfig:
    """LeRobot's train config for this run (optimizer/scheduler from the policy's own presets,
    their peak learning rate `lr` where given)."""
    optimizer, scheduler = cfg.get_optimizer_preset(), cfg.get_scheduler_preset()
    if lr is not None:
        optimizer = dataclasses.replace(optimizer, lr=lr)
        if hasattr(scheduler, "peak_lr"):
            scheduler = dataclasses.replace(scheduler, peak_lr=lr)
    peft = None
    if preset.peft:
        known = {f.name for f in dataclasses.fields(PeftConfig)}
        peft = PeftConfig(**{k: v for k, v in preset.peft.items() if k in known})
    return TrainPipelineConfig(
        dataset=DatasetConfig(repo_id=f"insight/{root.name}", root=str(root)),
        policy=cfg,
        output_dir=run_dir,
        steps=steps,
        batch_size=preset.train.batch_size,
        seed=preset.train.seed,
        num_workers=0,
        save_freq=preset.train.save_freq,
        optimizer=optimizer,
        scheduler=scheduler,
        peft=peft,
    )


def _check_features(cfg, inputs, outputs, where: Path) -> None:
    theirs = {k: tuple(v.shape) for k, v in {**cfg.input_features, **cfg.output_features}.items()}
    ours = {k: tuple(v.shape) for k, v in {**inputs, **outputs}.items()}
    if theirs != ours:
        raise ValueError(
            f"checkpoint {where} was trained on features {theirs}, this dataset has {ours}"
        )


def _resolve_dataset(store: Store, dataset: str | Path) -> tuple[Path, list[DatasetRef], str]:
    path = Path(dataset)
    if (path / "meta" / "info.json").is_file():
        return path.resolve(), [], _safe_name(path.name)
    rec = store.require(str(dataset), "dataset")
    return store.path(rec.ref), [rec.ref], rec.ref.name


def resolve_checkpoint(store: Store, ckpt: str | Path) -> Path:
    """A checkpoint ref or dir -> its LeRobot `pretrained_model` dir."""
    path = Path(ckpt)
    if not path.exists():
        path = store.path(store.require(str(ckpt), "checkpoint").ref)
    return build.saved_model_dir(path)


def _safe_name(text: str) -> str:
    return slug(text, keep=r"a-z0-9_\-", max_len=50, default="dataset")
