"""Flywheel reports: markdown summary and PNG plots, written next to the dataset version."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from pydantic import BaseModel, Field  # noqa: E402

from insight.acquisition.evaluate import EvalReport  # noqa: E402
from insight.acquisition.trial import TrialResult  # noqa: E402


class CurvePoint(BaseModel):
    acquired_episodes: int  # accepted gap episodes in the training data
    acquired_primitives: int  # distinct acquired labels
    trials: int  # acquisition trials run so far
    success_rate: float


class FlywheelSummary(BaseModel):
    skill: str
    trials: int
    accepted: int
    acquired_episodes: int
    acquired_primitives: list[str]
    vlm_calls: int
    vlm_cache_hits: int
    wall_s: float
    oracle_agreement: float | None  # fraction of trials where the verdict matched the sim truth
    evaluation: EvalReport | None = None
    retention: list[EvalReport] = Field(default_factory=list)
    curve: list[CurvePoint] = Field(default_factory=list)

    @property
    def yield_rate(self) -> float:
        return self.accepted / self.trials if self.trials else 0.0


def plot_curve(points: list[CurvePoint], path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(5, 3.2))
    xs = [p.trials for p in points]
    ax.plot(xs, [100 * p.success_rate for p in points], "o-", color="#9f1c1f")
    for p in points:
        ax.annotate(f"{p.acquired_episodes} ep", (p.trials, 100 * p.success_rate),
                    textcoords="offset points", xytext=(4, 6), fontsize=8, color="grey")
    ax.set_xlabel("acquisition trials (total rollouts)")
    ax.set_ylabel("end-to-end success (%)")
    ax.set_ylim(-5, 105)
    ax.set_title("Success vs acquired rollouts")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_funnel(report: EvalReport, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(6, 0.4 * max(3, len(report.funnel)) + 1))
    labels = [f"{i + 1}. {f.label}" for i, f in enumerate(report.funnel)][::-1]
    rates = [100 * f.succeeded / max(report.episodes, 1) for f in report.funnel][::-1]
    ax.barh(labels, rates, color="#9f1c1f")
    for y, rate in enumerate(rates):
        ax.text(rate + 1, y, f"{rate:.0f}%", va="center", fontsize=8)
    ax.set_xlim(0, 110)
    ax.set_xlabel(f"cumulative success over {report.episodes} episodes (%)")
    ax.set_title(f"Per-primitive funnel: {report.task}")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_time(trials: list[TrialResult], path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(5, 3))
    vlm = [t.vlm_s for t in trials]
    ex = [t.exec_s for t in trials]
    xs = range(len(trials))
    ax.bar(xs, ex, label="execution", color="#d8a6a7")
    ax.bar(xs, vlm, bottom=ex, label="VLM (thinking)", color="#9f1c1f")
    ax.set_xlabel("trial")
    ax.set_ylabel("seconds")
    ax.set_title("Per-trial time decomposition")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def markdown(summary: FlywheelSummary, plots: dict[str, str]) -> str:
    s = summary
    lines = [
        f"# Flywheel report: {s.skill}",
        "",
        "| metric | value |",
        "|---|---|",
        f"| trials | {s.trials} |",
        f"| accepted trials (oracle) | {s.accepted} |",
        f"| acquisition yield | {100 * s.yield_rate:.0f}% |",
        f"| acquired gap episodes | {s.acquired_episodes} |",
        f"| acquired primitives | {', '.join(s.acquired_primitives) or '-'} |",
        f"| VLM calls (cache hits) | {s.vlm_calls} ({s.vlm_cache_hits}) |",
        f"| wall time | {s.wall_s:.0f} s |",
        f"| oracle agreement with sim truth | "
        f"{'-' if s.oracle_agreement is None else f'{100 * s.oracle_agreement:.0f}%'} |",
    ]
    if s.evaluation:
        e = s.evaluation
        checked = f"; VLM completion check on: {', '.join(e.completion_checked)}" if e.completion_checked else ""
        lines.append(f"| end-to-end success ({e.task}, {e.episodes} held-out seeds{checked}) | "
                     f"{100 * e.success_rate:.0f}% |")
    for r in s.retention:
        lines.append(f"| retention ({r.task}, {r.episodes} seeds) | {100 * r.success_rate:.0f}% |")
    if s.evaluation and s.evaluation.funnel:
        lines += ["", "## Per-primitive funnel", "", "| step | attempted | achieved (cumulative) |", "|---|---|---|"]
        lines += [f"| {f.label} | {f.attempted} | {f.succeeded} |" for f in s.evaluation.funnel]
    if plots:
        lines += ["", "## Plots", ""] + [f"- {k}: `{v}`" for k, v in plots.items()]
    return "\n".join(lines) + "\n"
