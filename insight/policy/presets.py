"""Policy presets (`configs/policy/<name>.yaml`) as a typed model."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from insight.config import list_presets, load_preset

KIND = "policy"


class TrainSettings(BaseModel):
    model_config = ConfigDict(extra="forbid")

    steps: int = Field(default=2000, ge=1)
    batch_size: int = Field(default=8, ge=1)
    save_freq: int = Field(default=500, ge=1)  # a resumable checkpoint every N steps
    seed: int = 0
    image_size: int | None = 64  # frames are resized to image_size x image_size (None: as stored)
    device: str = "cpu"


class PolicyPreset(BaseModel):
    """What to build (a LeRobot policy type + its config fields) and how to train it."""

    model_config = ConfigDict(extra="forbid")

    name: str
    description: str = ""
    type: str  # LeRobot policy type: smolvla, pi05, ...
    policy: dict[str, Any] = Field(default_factory=dict)  # fields of the LeRobot config class
    backbone: dict[str, Any] | None = None  # tiny local SmolVLM dims (cpu presets), see backbone.py
    pretrained: str | None = None  # base weights (hub id or local dir) to fine-tune
    peft: dict[str, Any] | None = None  # LeRobot PEFT overrides (method_type, r, target_modules...)
    needs: list[str] = Field(default_factory=list)  # "gpu", "hub": where this preset can run
    train: TrainSettings = Field(default_factory=TrainSettings)


def load_policy_preset(name: str) -> PolicyPreset:
    """Load a preset by name; unknown names raise PresetError with a close-name suggestion."""
    return PolicyPreset(name=name, **load_preset(KIND, name))


def policy_presets() -> list[PolicyPreset]:
    return [load_policy_preset(n) for n in list_presets(KIND)]
