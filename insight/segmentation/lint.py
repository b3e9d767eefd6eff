"""Label hygiene: labels a policy cannot tell apart, and labels differing only at the end."""

from __future__ import annotations

import difflib
import re
from itertools import combinations

from pydantic import BaseModel

from insight.segmentation.config import LintConfig


class LintFinding(BaseModel):
    kind: str  # "near_duplicate" | "differs_only_at_end"
    labels: tuple[str, str]
    detail: str


class LabelLintError(ValueError):
    """Raised when lint findings exist and the config says to fail."""


def _words(label: str) -> list[str]:
    return re.findall(r"[a-z0-9]+", label.lower())


def similarity(a: str, b: str) -> float:
    """1 - normalized edit distance of the normalized strings (difflib ratio)."""
    return difflib.SequenceMatcher(None, " ".join(_words(a)), " ".join(_words(b))).ratio()


def jaccard(a: str, b: str) -> float:
    wa, wb = set(_words(a)), set(_words(b))
    return len(wa & wb) / len(wa | wb) if wa | wb else 1.0


def lint_labels(labels: list[str], cfg: LintConfig) -> list[LintFinding]:
    """Findings over every pair of distinct labels."""
    findings: list[LintFinding] = []
    for a, b in combinations(sorted(set(labels)), 2):
        wa, wb = _words(a), _words(b)
        sim, jac = similarity(a, b), jaccard(a, b)
        if wa == wb or sim > cfg.max_similarity or jac > cfg.max_jaccard:
            findings.append(
                LintFinding(
                    kind="near_duplicate",
                    labels=(a, b),
                    detail=f"similarity {sim:.2f} (max {cfg.max_similarity}), "
                    f"token jaccard {jac:.2f} (max {cfg.max_jaccard})",
                )
            )
        n = cfg.tail_words
        if n and len(wa) > n and len(wb) > n and wa != wb and wa[:-n] == wb[:-n]:
            findings.append(
                LintFinding(
                    kind="differs_only_at_end",
                    labels=(a, b),
                    detail=f"identical except the last {n} word(s): {wa[-n:]} vs {wb[-n:]}",
                )
            )
    return findings


def format_findings(findings: list[LintFinding]) -> str:
    return "\n".join(f"{f.kind}: {f.labels[0]!r} ~ {f.labels[1]!r} ({f.detail})" for f in findings)
