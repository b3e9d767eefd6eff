"""`vlm:` configuration (presets in configs/vlm/*.yaml); every knob the layer reads lives here."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid")


class RetryConfig(_Section):
    """Backoff for transient failures (429, 5xx, timeouts, dropped connections)."""

    max_retries: int = Field(default=4, ge=0)
    backoff_s: float = Field(default=1.0, ge=0.0)
    max_backoff_s: float = Field(default=30.0, ge=0.0)


class BoundsConfig(_Section):
    """Largest gap motion a proposal may ask for; larger replies are rejected, not clipped."""

    max_translation_m: float = Field(default=0.3, gt=0.0)
    max_rotation_deg: float = Field(default=270.0, gt=0.0)


class PricingConfig(_Section):
    """USD per million tokens, for the ledger's cost column (0 = unknown/free)."""

    input_per_mtok: float = 0.0
    output_per_mtok: float = 0.0


class SimErrorModel(_Section):
    """Noise the offline grounded backend injects to mimic a fallible VLM (all off by default)."""

    seed: int = 0
    wrong_axis_rate: float = Field(default=0.0, ge=0.0, le=1.0)
    magnitude_noise: float = Field(default=0.0, ge=0.0)  # relative std of the magnitude
    oracle_false_positive_rate: float = Field(default=0.0, ge=0.0, le=1.0)
    oracle_false_negative_rate: float = Field(default=0.0, ge=0.0, le=1.0)
    done_false_positive_rate: float = Field(default=0.0, ge=0.0, le=1.0)
    done_false_negative_rate: float = Field(default=0.0, ge=0.0, le=1.0)
    latency_s: float = Field(default=0.0, ge=0.0)


class ReplayConfig(_Section):
    cassette: Path | None = None
    match: str = Field(default="exact", pattern="^(exact|role_order)$")


class CompletionConfig(_Section):
    """Temporal voting for primitive-completion checks."""

    consecutive: int = Field(default=2, ge=1)  # fire after this many consecutive "done"
    check_every: int = Field(default=5, ge=1)  # control steps between checks
    warmup_steps: int = Field(default=10, ge=0)  # no checks before this step


class VLMConfig(_Section):
    type: str = "sim"
    model: str = ""
    base_url: str | None = None
    api_key_env: str | None = None  # default: GEMINI_API_KEY / OPENAI_API_KEY per backend
    timeout_s: float = Field(default=60.0, gt=0.0)
    temperature: float = 0.0
    max_output_tokens: int = Field(default=2048, gt=0)
    json_mode: bool = True
    image_format: str = Field(default="png", pattern="^(png|jpeg)$")
    cache: bool = True
    prompts: dict[str, str] = Field(default_factory=dict)  # role -> version pin, e.g. plan: v1
    retry: RetryConfig = Field(default_factory=RetryConfig)
    bounds: BoundsConfig = Field(default_factory=BoundsConfig)
    pricing: PricingConfig = Field(default_factory=PricingConfig)
    sim: SimErrorModel = Field(default_factory=SimErrorModel)
    replay: ReplayConfig = Field(default_factory=ReplayConfig)
    completion: CompletionConfig = Field(default_factory=CompletionConfig)

    @classmethod
    def coerce(cls, config: VLMConfig | dict[str, Any] | None) -> VLMConfig:
        """Accept a VLMConfig, a `vlm:` section, or a whole config holding one."""
        if isinstance(config, VLMConfig):
            return config
        data = dict(config or {})
        if isinstance(data.get("vlm"), dict):
            data = data["vlm"]
        return cls.model_validate(data)


def load_vlm_preset(name: str) -> VLMConfig:
    from insight.config import load_preset

    return VLMConfig.coerce(load_preset("vlm", name))
