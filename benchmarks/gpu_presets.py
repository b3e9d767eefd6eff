"""GPU presets on real hardware: step time, peak memory and trainable parameters per preset.

    .venv/bin/python benchmarks/gpu_presets.py                       # pi05-lora, cpu-small on CUDA
    .venv/bin/python benchmarks/gpu_presets.py --tiny --device cpu --steps 2 --batch 2

Each preset is built with random weights (no hub: `pi05-lora` at full size, its LoRA wrapped as
the preset configures it) and trained for `--steps` optimizer steps on synthetic batches of the
shapes `insight train` feeds it: two square views at the preset's image size, 7-D state, 8-D
action chunks (progress included); pi0.5 gets random language tokens in place of the paligemma
tokenizer's output (the tokenizer is on the hub). The first step is a warm-up, the rest are timed;
peak memory is CUDA's allocator peak over the timed steps, or peak RSS on CPU. Step-time ratios are
against the first preset of the same run. `--tiny` shrinks every pi0.5 layer (lerobot builds only
its 2B and 300M gemma variants) so the same code path runs on a CPU in seconds.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import gc
import logging
import re
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any
from unittest import mock

import torch
from lerobot.configs import FeatureType, PolicyFeature, PreTrainedConfig
from lerobot.policies import PreTrainedPolicy
from lerobot.policies.pi05 import modeling_pi05
from lerobot.utils.constants import ACTION, OBS_LANGUAGE_ATTENTION_MASK, OBS_LANGUAGE_TOKENS

from insight.policy import build
from insight.policy.data import ACTION_DIM, STATE
from insight.policy.presets import PolicyPreset, load_policy_preset
from insight.robots.base import CAMERAS, STATE_NAMES

PRESETS = "pi05-lora,cpu-small"
PROMPT_TOKENS = 80  # about what a label and 32 discretized state values tokenize to (pi05 prompt)
LABEL = "pick up the block"
# the smallest layers lerobot's pi05 code accepts: 8 query heads and 1 kv head (its attention
# reshapes to 8 heads), a width SigLIP's projector maps onto
TINY_GEMMA = modeling_pi05.GemmaConfig(
    width=64, depth=2, mlp_dim=128, num_heads=8, num_kv_heads=1, head_dim=8
)
TINY_SIGLIP = {
    "hidden_size": 32,
    "num_hidden_layers": 2,
    "num_attention_heads": 2,
    "intermediate_size": 64,
    "patch_size": 32,
}


@dataclasses.dataclass(frozen=True)
class Result:
    preset: str
    total: int
    trainable: int
    step_s: float
    peak_bytes: int


@contextlib.contextmanager
def tiny_pi05() -> Iterator[None]:
    """pi0.5 with every module kept but each small: lerobot hard-codes the gemma dims per variant
    and SigLIP's sizes (the preset's model has 4.1B parameters); its classes and forward run
    unchanged."""
    real = modeling_pi05.PaliGemmaForConditionalGenerationWithPiGemma

    def small_paligemma(config: Any) -> torch.nn.Module:
        for key, value in TINY_SIGLIP.items():
            setattr(config.vision_config, key, value)
        config.vision_config.projection_dim = TINY_GEMMA.width
        return real(config=config)

    with (
        mock.patch.object(modeling_pi05, "get_gemma_config", lambda _variant: TINY_GEMMA),
        mock.patch.object(
            modeling_pi05, "PaliGemmaForConditionalGenerationWithPiGemma", small_paligemma
        ),
    ):
        yield


def features(image_size: int) -> tuple[dict[str, PolicyFeature], dict[str, PolicyFeature]]:
    """What `insight train` declares: both cameras, the robot state, the 8-D action."""
    inputs = {
        f"observation.images.{cam}": PolicyFeature(
            type=FeatureType.VISUAL, shape=(3, image_size, image_size)
        )
        for cam in CAMERAS
    }
    inputs[STATE] = PolicyFeature(type=FeatureType.STATE, shape=(len(STATE_NAMES),))
    return inputs, {ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(ACTION_DIM,))}


def build_random(
    preset: PolicyPreset, device: str, cache: Path
) -> tuple[PreTrainedPolicy, PreTrainedConfig]:
    """The preset's policy with random weights, LoRA-wrapped if the preset says so; its tensors are
    created on `device` (a full-size pi0.5 is initialized there, not in host memory first)."""
    offline = preset.model_copy(update={"pretrained": None})
    image_size = preset.train.image_size or 224
    cfg = build.policy_config(offline, *features(image_size), cache)
    cfg.device = device
    cfg.pretrained_path = preset.pretrained  # named only: wrap_with_peft refuses LoRA without one
    with torch.device(device):
        policy = build.build_policy(offline, cfg)
    return policy, cfg


def language_vocab(policy: PreTrainedPolicy) -> int | None:
    """The token-id range of a VLA's language embedding (None for a policy without one)."""
    emb = [m for n, m in policy.named_modules() if n.endswith("language_model.embed_tokens")]
    return emb[0].num_embeddings if emb else None


def synthetic_batch(
    cfg: PreTrainedConfig, batch: int, vocab: int | None, device: str
) -> dict[str, Any]:
    """A preprocessed batch: images in [0, 1], normalized state and action chunks, the label,
    and (for a VLA) right-padded prompt tokens as its tokenizer step would emit them."""
    out: dict[str, Any] = {
        key: torch.rand(batch, *ft.shape, device=device)
        if ft.type is FeatureType.VISUAL
        else torch.randn(batch, *ft.shape, device=device)
        for key, ft in cfg.input_features.items()
    }
    chunk = int(getattr(cfg, "chunk_size", 1))
    out[ACTION] = torch.randn(batch, chunk, ACTION_DIM, device=device)
    out[f"{ACTION}_is_pad"] = torch.zeros(batch, chunk, dtype=torch.bool, device=device)
    out["task"] = [LABEL] * batch
    if vocab is not None:
        length = int(cfg.tokenizer_max_length)
        out[OBS_LANGUAGE_TOKENS] = torch.randint(0, vocab, (batch, length), device=device)
        mask = torch.zeros(batch, length, dtype=torch.bool, device=device)
        mask[:, : min(PROMPT_TOKENS, length)] = True
        out[OBS_LANGUAGE_ATTENTION_MASK] = mask
    return out


def sync(device: str) -> None:
    if device.startswith("cuda"):
        torch.cuda.synchronize()


def reset_peak(device: str) -> None:
    """Start a fresh peak: CUDA's allocator counter, or the kernel's VmHWM (clear_refs 5)."""
    if device.startswith("cuda"):
        torch.cuda.reset_peak_memory_stats()
    else:
        Path("/proc/self/clear_refs").write_text("5")


def peak_bytes(device: str) -> int:
    if device.startswith("cuda"):
        return int(torch.cuda.max_memory_allocated())
    status = Path("/proc/self/status").read_text()
    match = re.search(r"VmHWM:\s+(\d+) kB", status)
    return int(match.group(1)) * 1024 if match else 0


def run_preset(preset: PolicyPreset, device: str, steps: int, batch: int, cache: Path) -> Result:
    """Build, warm up one step, then time `steps` optimizer steps (the train loop's update:
    forward, backward, clip, optimizer and scheduler step)."""
    policy, cfg = build_random(preset, device, cache)
    params = list(policy.parameters())
    total = sum(p.numel() for p in params)
    trainable = sum(p.numel() for p in params if p.requires_grad)
    opt_cfg = cfg.get_optimizer_preset()
    optimizer = opt_cfg.build(policy.parameters())
    scheduler = cfg.get_scheduler_preset().build(optimizer, steps + 1)
    data = synthetic_batch(cfg, batch, language_vocab(policy), device)
    policy.train()

    def step() -> None:
        loss, _ = policy.forward(data)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(params, opt_cfg.grad_clip_norm)
        optimizer.step()
        optimizer.zero_grad()
        if scheduler is not None:
            scheduler.step()

    step()
    sync(device)
    reset_peak(device)
    t = time.perf_counter()
    for _ in range(steps):
        step()
    sync(device)
    step_s = (time.perf_counter() - t) / steps
    return Result(preset.name, total, trainable, step_s, peak_bytes(device))


def report(results: list[Result], device: str) -> list[str]:
    """One line per preset, then each preset's step time against the first's."""
    memory = "peak CUDA allocated" if device.startswith("cuda") else "peak RSS"
    lines = [
        f"{r.preset}: params {r.total:,} total, {r.trainable:,} trainable "
        f"({r.trainable / r.total:.2%}); step {1000 * r.step_s:.1f} ms; "
        f"{memory} {r.peak_bytes / 2**30:.2f} GiB"
        for r in results
    ]
    first = results[0]
    lines += [
        f"ratio step time {r.preset} / {first.preset}: {r.step_s / first.step_s:.2f}"
        for r in results[1:]
    ]
    return lines


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", choices=["cuda", "cpu"], default="cuda")
    ap.add_argument("--steps", type=int, default=10, help="timed steps (after one warm-up)")
    ap.add_argument("--batch", type=int, default=None, help="default: each preset's batch size")
    ap.add_argument("--tiny", action="store_true", help="pi0.5 with small layers (code path check)")
    ap.add_argument("--presets", default=PRESETS, help="comma-separated policy presets")
    args = ap.parse_args(argv)
    if args.steps < 1:
        ap.error("--steps must be >= 1")
    return args


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    if args.device == "cuda" and not torch.cuda.is_available():
        sys.exit("error: --device cuda asked, but torch finds no CUDA device here")
    logging.disable(logging.WARNING)
    torch.manual_seed(0)
    presets = [load_policy_preset(n.strip()) for n in args.presets.split(",") if n.strip()]
    name = (
        torch.cuda.get_device_name()
        if args.device == "cuda"
        else f"CPU, {torch.get_num_threads()} threads"
    )
    print(
        f"device {name}; {args.steps} timed steps after 1 warm-up; "
        f"pi0.5 {'tiny (code path check, not a speed figure)' if args.tiny else 'full size'}"
    )
    results = []
    with (
        tempfile.TemporaryDirectory() as cache,
        tiny_pi05() if args.tiny else contextlib.nullcontext(),
    ):
        for preset in presets:
            batch = args.batch or preset.train.batch_size
            print(
                f"{preset.name}: {preset.type}, batch {batch}, image {preset.train.image_size}",
                flush=True,
            )
            results.append(run_preset(preset, args.device, args.steps, batch, Path(cache)))
            gc.collect()  # PEFT's reference cycles: free this preset before the next one's peak
    print("\n".join(report(results, args.device)))


if __name__ == "__main__":
    main()
