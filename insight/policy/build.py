"""Build LeRobot policy configs and policies from a preset (fresh, from a base, or from a
checkpoint)."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import draccus
from lerobot.configs import PolicyFeature, PreTrainedConfig
from lerobot.policies import PreTrainedPolicy
from lerobot.policies.factory import get_policy_class, make_policy_config
from peft import PeftConfig, PeftModel

import insight.policy.film_cnn  # noqa: F401 - registers the film_cnn policy type with LeRobot
from insight.policy.backbone import backbone_dir
from insight.policy.presets import PolicyPreset

PRETRAINED_DIR = "pretrained_model"
BACKBONE_DIR = "backbone"  # the local VLM config/tokenizer a checkpoint was built with
ADAPTER_CONFIG = "adapter_config.json"
CONFIG_FILE = "config.json"


def policy_config(
    preset: PolicyPreset,
    inputs: dict[str, PolicyFeature],
    outputs: dict[str, PolicyFeature],
    cache_root: Path,
) -> PreTrainedConfig:
    """The LeRobot config for `preset` with our features (a tiny backbone is built if declared)."""
    fields = dict(preset.policy)
    if preset.backbone is not None:
        fields["vlm_model_name"] = str(
            backbone_dir(Path(cache_root) / "backbones", preset.backbone)
        )
    if "resize_imgs_with_padding" in fields:
        fields["resize_imgs_with_padding"] = tuple(fields["resize_imgs_with_padding"])
    if "image_resolution" in fields:
        fields["image_resolution"] = tuple(fields["image_resolution"])
    if preset.pretrained:
        local = Path(preset.pretrained)  # a saved policy here, else a hub id (GPU presets)
        base = (
            load_config(local)
            if local.is_dir()
            else PreTrainedConfig.from_pretrained(preset.pretrained)
        )
        cfg = base.__class__(**{**_fields_of(base), **fields})
        cfg.pretrained_path = preset.pretrained
    else:
        cfg = make_policy_config(preset.type, **fields)
    cfg.device = preset.train.device
    cfg.push_to_hub = False
    cfg.input_features = dict(inputs)
    cfg.output_features = dict(outputs)
    return cfg


def _fields_of(cfg: PreTrainedConfig) -> dict:
    skip = {"input_features", "output_features", "pretrained_path"}
    return {
        f.name: getattr(cfg, f.name)
        for f in dataclasses.fields(cfg)
        if f.init and f.name not in skip
    }


def build_policy(preset: PolicyPreset, cfg: PreTrainedConfig) -> PreTrainedPolicy:
    """A fresh policy (random init), or the preset's base weights; LoRA-wrapped if the preset says
    so."""
    cls = get_policy_class(cfg.type)
    if preset.pretrained:
        policy = cls.from_pretrained(preset.pretrained, config=cfg)
    else:
        policy = cls(cfg)
    policy.to(cfg.device)
    if preset.peft:
        policy = policy.wrap_with_peft(peft_cli_overrides=dict(preset.peft))
    return policy


def load_checkpoint_policy(model_dir: Path, *, trainable: bool, device: str | None = None):
    """Load a saved policy (full weights or a LoRA adapter on its base) from `model_dir`."""
    model_dir = Path(model_dir)
    cfg = load_config(model_dir)
    _relocate_backbone(cfg, model_dir)
    if device:
        cfg.device = device
    cls = get_policy_class(cfg.type)
    if (model_dir / ADAPTER_CONFIG).is_file():
        base_path = PeftConfig.from_pretrained(str(model_dir)).base_model_name_or_path
        if not base_path:
            raise ValueError(f"LoRA adapter {model_dir} does not name its base policy")
        cfg.use_peft = False
        base = cls.from_pretrained(base_path, config=cfg)
        policy = PeftModel.from_pretrained(base, str(model_dir), is_trainable=trainable)
        policy.config.use_peft = True
    else:
        policy = cls.from_pretrained(model_dir, config=cfg)
    policy.to(cfg.device)
    return policy, cfg


def saved_model_dir(path: Path) -> Path:
    """The folder holding a saved policy's `config.json`: a checkpoint's `pretrained_model/`,
    or `path` itself."""
    model = path / PRETRAINED_DIR if (path / PRETRAINED_DIR).is_dir() else path
    if not (model / CONFIG_FILE).is_file():
        raise FileNotFoundError(f"no policy checkpoint ({CONFIG_FILE}) under {path}")
    return model


def load_config(model_dir: Path) -> PreTrainedConfig:
    """A saved policy's config, decoded from its `config.json` here: lerobot's
    `PreTrainedConfig.from_pretrained` passes it through a temporary file it never removes (one
    `/tmp/tmp*.json` left per load)."""
    path = Path(model_dir) / CONFIG_FILE
    try:
        raw = json.loads(path.read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"{path} not found: {model_dir} holds no saved policy") from None
    kind = raw.pop("type", None) if isinstance(raw, dict) else None
    if kind not in PreTrainedConfig.get_known_choices():
        raise ValueError(
            f"{path}: field 'type' is {kind!r}, expected a policy type, one of "
            f"{sorted(PreTrainedConfig.get_known_choices())}"
        )
    return draccus.decode(PreTrainedConfig.get_choice_class(kind), raw)


def _relocate_backbone(cfg: PreTrainedConfig, model_dir: Path) -> None:
    """Point a checkpoint's tiny backbone at the copy stored beside it (the cache may be gone)."""
    local = model_dir / BACKBONE_DIR
    if local.is_dir() and hasattr(cfg, "vlm_model_name"):
        cfg.vlm_model_name = str(local)


def save_backbone(cfg: PreTrainedConfig, model_dir: Path) -> None:
    """Copy a locally built backbone into the checkpoint so it loads anywhere."""
    src = Path(getattr(cfg, "vlm_model_name", "") or "")
    if src.is_dir() and (src / CONFIG_FILE).is_file():
        shutil.copytree(src, Path(model_dir) / BACKBONE_DIR, dirs_exist_ok=True)


def processor_overrides(cfg: PreTrainedConfig, model_dir: Path) -> dict:
    """Pre-processor overrides that point the tokenizer at the checkpoint's own backbone copy."""
    local = Path(model_dir) / BACKBONE_DIR
    if not local.is_dir():
        return {}
    return {
        "tokenizer_processor": {"tokenizer_name": str(local)},
        "device_processor": {"device": cfg.device},
    }


def read_json(path: Path) -> dict:
    return json.loads(Path(path).read_text())
