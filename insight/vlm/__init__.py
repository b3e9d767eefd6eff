"""The VLM layer: planning, gap proposals, oracle and completion checks, and segmentation
alignment behind one interface, with strict JSON replies, a response cache and a call ledger.

    vlm = make_vlm(load_vlm_preset("sim"), store=store, grounding=env)
    plan = vlm.plan(task.instruction, vocabulary, [obs.images["scene"]])
"""

from insight.vlm.base import ROLES, VLM, VLMInfo
from insight.vlm.config import CompletionConfig, VLMConfig, load_vlm_preset
from insight.vlm.errors import VLMError, VLMUnavailable
from insight.vlm.ledger import CallRecord, Ledger, summarize
from insight.vlm.registry import backend_names, make_vlm, register_backend
from insight.vlm.voting import CompletionVoter

__all__ = [
    "ROLES",
    "VLM",
    "CallRecord",
    "CompletionConfig",
    "CompletionVoter",
    "Ledger",
    "VLMConfig",
    "VLMError",
    "VLMInfo",
    "VLMUnavailable",
    "backend_names",
    "load_vlm_preset",
    "make_vlm",
    "register_backend",
    "summarize",
]
