"""GPU presets are real code paths: pi0.5 is built at full size on the meta device (no memory,
no weights) with our 8-D action and two 224x224 views, and LoRA wraps backbone + action expert.
What needs hub weights or the paligemma tokenizer is skipped with the reason."""

from __future__ import annotations

import re

import pytest
import torch
from lerobot.configs import FeatureType, PolicyFeature

from insight.policy import build
from insight.policy.presets import load_policy_preset

INPUTS = {
    "observation.state": PolicyFeature(type=FeatureType.STATE, shape=(7,)),
    "observation.images.scene": PolicyFeature(type=FeatureType.VISUAL, shape=(3, 224, 224)),
    "observation.images.wrist": PolicyFeature(type=FeatureType.VISUAL, shape=(3, 224, 224)),
}
OUTPUTS = {"action": PolicyFeature(type=FeatureType.ACTION, shape=(8,))}


def _offline(preset):
    """The preset without its hub base (its weights cannot be fetched here)."""
    return preset.model_copy(update={"pretrained": None})


def test_pi05_lora_builds_and_targets_backbone_and_expert(tmp_path):
    preset = load_policy_preset("pi05-lora")
    cfg = build.policy_config(_offline(preset), INPUTS, OUTPUTS, tmp_path)
    assert cfg.type == "pi05" and tuple(cfg.image_resolution) == (224, 224)
    assert cfg.action_feature.shape == (8,)
    cfg.device = "meta"
    with torch.device("meta"):
        policy = build.build_policy(_offline(preset).model_copy(update={"peft": None}), cfg)
    names = [n for n, _ in policy.named_modules()]
    target = preset.peft["target_modules"]
    hits = [n for n in names if re.fullmatch(target, n)]
    assert any(".language_model." in n for n in hits), "LoRA must reach the VLM backbone"
    assert any(".gemma_expert." in n for n in hits), "LoRA must reach the action expert"
    cfg.pretrained_path = preset.pretrained  # wrap_with_peft insists on a base to fine-tune
    peft_policy = policy.wrap_with_peft(peft_cli_overrides=dict(preset.peft))
    trainable = sum(p.numel() for p in peft_policy.parameters() if p.requires_grad)
    total = sum(p.numel() for p in peft_policy.parameters())
    assert 0 < trainable < 0.05 * total


def test_pi05_processor_needs_hub_tokenizer(tmp_path):
    from lerobot.policies.factory import make_pre_post_processors

    cfg = build.policy_config(_offline(load_policy_preset("pi05-lora")), INPUTS, OUTPUTS, tmp_path)
    cfg.device = "cpu"
    try:
        make_pre_post_processors(cfg, dataset_stats=None)
    except OSError as e:
        pytest.skip(f"pi05 pre-processor needs the paligemma tokenizer from the hub (offline): {e}")


def test_smolvla_lora_preset_config():
    preset = load_policy_preset("smolvla-lora")
    assert preset.type == "smolvla" and preset.pretrained == "lerobot/smolvla_base"
    try:
        from lerobot.configs import PreTrainedConfig

        PreTrainedConfig.from_pretrained(preset.pretrained)
    except Exception as e:  # noqa: BLE001 - offline hub errors vary by version
        pytest.skip(
            f"smolvla-lora needs lerobot/smolvla_base from the hub (offline): {type(e).__name__}"
        )
