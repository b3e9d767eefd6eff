"""`vlm:` configuration (presets in configs/vlm/*.yaml); every knob the layer reads lives here."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from insight.config import PresetError, first_error, load_preset


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid")


class RetryConfig(_Section):
    """Backoff for transient failures (429, 5xx, timeouts, dropped connections), and how often a
    reply the checks reject is asked again with the reason (a repair turn)."""

    max_retries: int = Field(default=4, ge=0)
    # a reply is re-asked up to this many times; one was too few for a planner that rewords a step
    # (the fallible sim's plans failed twice in a row in about 1 evaluation episode of 100)
    max_repairs: int = Field(default=2, ge=0)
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


Rate = Field(default=0.0, ge=0.0, le=1.0)


class SimErrorModel(_Section):
    """How the offline grounded backend errs like a VLM (all off by default: `sim_exact`).

    Each role answers from the simulator's state and then errs: plans reword, drop or merge
    steps; gap proposals read the state with noise, round like a model and confuse axes or
    signs; judgements (oracle, completion check) are wrong at base rates that rise to a coin
    flip as the state nears the predicate's threshold; segmentation boundaries land a few
    frames off, or at another motion change (less often in the refinement's local window).
    The defaults of `configs/vlm/sim.yaml` say where each figure comes from. `error_scale`
    multiplies every rate, noise and width (`sim_doubled`), rates capped at 1 and judgement
    errors at 0.5.
    """

    seed: int = 0
    error_scale: float = Field(default=1.0, ge=0.0)
    # plan (the `plan` role; segmentation's plan is exact): per plan, one step is affected
    plan_reword_rate: float = Rate  # a known label reworded (half cosmetic, half a synonym)
    plan_drop_rate: float = Rate  # a step left out
    plan_merge_rate: float = Rate  # two adjacent steps merged into one label
    # gap proposals
    wrong_axis_rate: float = Rate  # another axis of the same kind (translation / rotation)
    sign_flip_rate: float = Rate
    magnitude_noise: float = Field(default=0.0, ge=0.0)  # relative std of the estimate
    translation_noise_m: float = Field(default=0.0, ge=0.0)  # std of the perceived state, m
    rotation_noise_deg: float = Field(default=0.0, ge=0.0)  # std of the perceived state, deg
    round_m: float = Field(default=0.0, ge=0.0)  # answers are multiples of this (0 = exact)
    round_deg: float = Field(default=0.0, ge=0.0)
    already_complete_false_positive_rate: float = Rate  # says done when it is not: no motion
    already_complete_false_negative_rate: float = Rate  # proposes a motion for a done step
    failure_memory: float = Rate  # weight taken off an axis an earlier attempt failed with
    failure_step: float = Field(default=0.0, ge=0.0)  # relative: beyond an attempt that fell short
    # judgements: P(wrong) = base + (0.5 - base) * exp(-|margin| / boundary_width)
    oracle_false_positive_rate: float = Rate
    oracle_false_negative_rate: float = Rate
    done_false_positive_rate: float = Rate
    done_false_negative_rate: float = Rate
    boundary_width: float = Field(
        default=0.0, ge=0.0
    )  # in margin units (sim/tasks/margins.py); 0 = none
    # segmentation (`align_frames`, `refine_boundary`), per boundary, at most one error each:
    # offsets are in the frame lines of the request (align_frames sees subsampled frames)
    align_offset_rate: float = Rate  # a boundary a few frame lines off the motion change
    align_offset_frames: float = Field(default=0.0, ge=0.0)  # std of that offset (never 0 lines)
    align_wrong_change_rate: float = Rate  # a boundary at another motion change of its two steps
    refine_offset_rate: float = Rate  # the same inside the refinement's short local window
    refine_offset_frames: float = Field(default=0.0, ge=0.0)
    refine_wrong_change_rate: float = Rate
    latency_s: float = Field(default=0.0, ge=0.0)

    def rate(self, name: str) -> float:
        return min(1.0, getattr(self, name) * self.error_scale)

    def scaled(self, name: str) -> float:
        return getattr(self, name) * self.error_scale

    def judgement_error(self, truth: bool, margin: float, role: str) -> float:
        """P(the judgement is wrong) for a state `margin` units from the threshold."""
        base = self.rate(f"{role}_false_negative_rate" if truth else f"{role}_false_positive_rate")
        width = self.scaled("boundary_width")
        if width <= 0.0:
            return base
        base = min(base, 0.5)
        return (
            base
            if not math.isfinite(margin)
            else base + (0.5 - base) * math.exp(-abs(margin) / width)
        )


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
    """A configs/vlm preset by name or path (`extends: <preset>` starts from another preset)."""
    try:
        return VLMConfig.coerce(load_preset("vlm", name))
    except ValidationError as e:
        raise PresetError(f"vlm preset {name!r}: {first_error(e, 'vlm')}") from None
