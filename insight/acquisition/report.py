"""Flywheel reports: markdown summary and PNG plots, written next to the dataset version."""

from __future__ import annotations

import base64
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
from pydantic import BaseModel, Field  # noqa: E402

from insight.acquisition.evaluate import ORACLE, EvalReport  # noqa: E402
from insight.acquisition.trial import TrialResult  # noqa: E402


class CurvePoint(BaseModel):
    acquired_episodes: int  # accepted gap episodes in the training data
    acquired_primitives: int  # distinct acquired labels
    trials: int  # acquisition trials run so far, over every acquisition of the skill
    success_rate: float
    buffer: str | None = (
        None  # the trial buffer this point's data came from (None: before acquisition)
    )
    buffer_trials: int = 0  # trials run into that buffer by then


def cumulative_trials(history: list[CurvePoint], buffer: str | None, trials: int) -> int:
    """Total trials after a run that ran `trials` into `buffer`: a run with a bigger target from the
    same policy resumes the same buffer (its earlier trials count once), one from another policy
    adds."""
    runs = {
        p.buffer: p.buffer_trials for p in history if p.buffer not in (None, buffer)
    }  # a buffer only grows
    unkept = max(
        (p.trials for p in history if p.buffer is None), default=0
    )  # points from reports without buffers
    return trials + sum(runs.values()) + unkept


class OracleScore(BaseModel):
    """The oracle's verdicts on trials against what the simulator says happened."""

    judged: int  # trials with a verdict and a true outcome
    true_successes: int
    accepted: int
    true_positives: int

    @property
    def precision(self) -> float | None:
        """Of the accepted trials, the share that truly succeeded (the data's purity)."""
        return self.true_positives / self.accepted if self.accepted else None

    @property
    def recall(self) -> float | None:
        """Of the truly successful trials, the share accepted."""
        return self.true_positives / self.true_successes if self.true_successes else None

    @property
    def agreement(self) -> float | None:
        agree = self.judged - self.accepted - self.true_successes + 2 * self.true_positives
        return agree / self.judged if self.judged else None

    @classmethod
    def of(cls, results: list[TrialResult]) -> OracleScore | None:
        judged = [  # (the oracle said completed, sim truth) of each judged trial
            (r.verdict.completed, r.truth_success)
            for r in results
            if r.error is None and r.verdict is not None and r.truth_success is not None
        ]
        if not judged:
            return None
        return cls(
            judged=len(judged),
            true_successes=sum(truth for _, truth in judged),
            accepted=sum(said for said, _ in judged),
            true_positives=sum(said and truth for said, truth in judged),
        )


class FlywheelSummary(BaseModel):
    skill: str
    vlm: str = "sim"  # the configs/vlm preset every VLM answer of the run came from
    oracle_used: bool = True  # False: the no-oracle ablation accepted every trial without error
    failure_aware: bool = False
    axis_locked: bool = True  # acquired gaps ran on their axis, within their training travel
    median_gaps: list[str] = Field(default_factory=list)  # locked gaps ending at median travel
    train_seed: int | None = None  # the evaluated checkpoint's training seed (None: not recorded)
    trials: int
    accepted: int
    acquired_episodes: int
    acquired_primitives: list[str]
    kept_known_episodes: int = 0  # checked known runs of accepted trials trained on (keeps_checked)
    checks_gaps: bool = False
    unchecked_gap_episodes: int = 0  # accepted trials' gaps whose step did not look done: left out
    vlm_calls: int
    vlm_cache_hits: int
    wall_s: float
    oracle: OracleScore | None = None  # verdicts against sim truth (None without ground truth)
    before: EvalReport | None = None  # the base policy on the skill's task, before any acquisition
    evaluation: EvalReport | None = None
    retention: list[EvalReport] = Field(default_factory=list)
    curve: list[CurvePoint] = Field(default_factory=list)

    @property
    def yield_rate(self) -> float:
        return self.accepted / self.trials if self.trials else 0.0

    @property
    def gap_lock_text(self) -> str:
        """How acquired gaps ran where that is not the default lock ('' where it is)."""
        if not self.axis_locked:
            return "acquired gaps not locked to their axis"
        if self.median_gaps:
            return f"{', '.join(repr(p) for p in self.median_gaps)} end at their median travel"
        return ""


def pct(x: float | None) -> str:
    """A rate as a whole percentage, "-" when undefined."""
    return "-" if x is None else f"{100 * x:.0f}%"


def failed_text(e: EvalReport) -> str:
    """The seeds that failed, so a reader can replay their scenes (`insight run-plan --seed S`)."""
    return f"; failed seeds {', '.join(map(str, e.failed_seeds))}" if e.failed_seeds else ""


def spread(runs: list[tuple[str, FlywheelSummary]]) -> list[str]:
    """Lines comparing runs that differ in one draw (the training seed, the checkpoint): each
    run's end-to-end and retention, then their mean and range. One run's 25 episodes cannot tell
    a 4-point difference from noise; how far apart the runs land is the part the draw explains."""
    evaluated = [(name, s, s.evaluation) for name, s in runs if s.evaluation is not None]
    if not evaluated:
        return []
    lines = [
        f"  {name}: end-to-end {e.successes}/{e.episodes} ({pct(e.success_rate)}), retention "
        + (", ".join(f"{r.task} {r.successes}/{r.episodes}" for r in s.retention) or "-")
        for name, s, e in evaluated
    ]
    rates = [e.success_rate for _, _, e in evaluated]
    lines.append(
        f"  over {len(rates)} runs: end-to-end mean {pct(sum(rates) / len(rates))}, "
        f"range {pct(min(rates))}-{pct(max(rates))}"
    )
    tasks = dict.fromkeys(r.task for _, s, _ in evaluated for r in s.retention)
    for task in tasks:
        got = [r for _, s, _ in evaluated for r in s.retention if r.task == task]
        lines.append(
            f"  retention {task}: {sum(r.successes for r in got)}/{sum(r.episodes for r in got)} "
            f"pooled, range {pct(min(r.success_rate for r in got))}-"
            f"{pct(max(r.success_rate for r in got))}"
        )
    return lines


#: (total task attempts, end-to-end success) the paper reports for a skill, drawn beside the curve
PAPER_POINTS = {
    "flip": [(479, 0.75)],
    "drawer_close": [(82, 1.0)],
    "twist": [(23, 0.92)],
    "pour": [(31, 0.96)],
}
#: the paper's success with every primitive scripted (fig. 4: a flip policy's ceiling)
PAPER_UPPER_BOUND = {"flip": 0.80}


def plot_curve(points: list[CurvePoint], path: Path, skill: str = "") -> Path:
    fig, ax = plt.subplots(figsize=(5.5, 3.4))
    xs = [p.trials for p in points]
    ax.plot(xs, [100 * p.success_rate for p in points], "o-", color="#9f1c1f", label="this run")
    for p in points:
        ax.annotate(
            f"{p.acquired_episodes} acquired",
            (p.trials, 100 * p.success_rate),
            textcoords="offset points",
            xytext=(4, 6),
            fontsize=8,
            color="grey",
        )
    if skill in PAPER_POINTS:
        px, py = zip(*PAPER_POINTS[skill], strict=True)
        ax.plot(px, [100 * y for y in py], "s", color="#4a6fa5", label="paper")
    if skill in PAPER_UPPER_BOUND:
        ax.axhline(
            100 * PAPER_UPPER_BOUND[skill],
            ls=":",
            color="#4a6fa5",
            lw=1,
            label="paper's upper bound",
        )
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    right = max([*xs, *(x for x, _ in PAPER_POINTS.get(skill, []))], default=1) or 1
    ax.set_xlim(-0.05 * right, 1.2 * right)
    ax.set_xlabel("acquisition trials (total rollouts)")
    ax.set_ylabel("end-to-end success (%)")
    ax.set_ylim(-5, 105)
    ax.set_title("Success vs acquisition trials")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_funnel(report: EvalReport, path: Path) -> Path:
    """The strict per-step checks, cumulative, with the task's own score as the last bar: a
    'move to' step that ends 1.2 cm off fails its 1 cm check yet often leads to success."""
    fig, ax = plt.subplots(figsize=(7.5, 0.4 * max(3, len(report.funnel) + 1) + 1.3))
    labels = [f"{i + 1}. {f.label}" for i, f in enumerate(report.funnel)]
    rates = [100 * f.succeeded / max(report.episodes, 1) for f in report.funnel]
    labels.append("task success (end state)")
    rates.append(100 * report.success_rate)
    colors = ["#9f1c1f"] * len(report.funnel) + ["#5a5a5a"]
    ax.barh(labels[::-1], rates[::-1], color=colors[::-1])
    for y, rate in enumerate(rates[::-1]):
        ax.text(rate + 1, y, f"{rate:.0f}%", va="center", fontsize=8)
    ax.set_xlim(0, 110)
    ax.set_xlabel(f"% of {report.episodes} episodes (task success judged by {report.judged_by})")
    ax.set_title(
        f"Per-primitive funnel: {report.task}\nsteps: this and every earlier step's strict sim "
        "check right after it; last: the task's score",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_time(trials: list[TrialResult], path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(6.5, 3))
    vlm = [t.vlm_s for t in trials]
    ex = [t.exec_s for t in trials]
    xs = range(len(trials))
    ax.bar(xs, ex, label="execution", color="#d8a6a7")
    ax.bar(xs, vlm, bottom=ex, label="VLM (thinking)", color="#9f1c1f")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("trial")
    ax.set_ylabel("seconds")
    ax.set_title("Per-trial time decomposition")
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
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
        f"| kept known episodes (checked approaches) | {s.kept_known_episodes} |",
        *(
            [
                "| accepted trials' gaps left out (step did not look done) | "
                f"{s.unchecked_gap_episodes} |"
            ]
            if s.checks_gaps
            else []
        ),
        f"| VLM calls (cache hits) | {s.vlm_calls} ({s.vlm_cache_hits}) |",
        f"| wall time | {s.wall_s:.0f} s |",
        *([f"| policy training seed | {s.train_seed} |"] if s.train_seed is not None else []),
        f"| VLM preset | {s.vlm}"
        f"{'' if s.oracle_used else ' (no oracle: every trial without error accepted)'}"
        f"{', failure-aware proposals' if s.failure_aware else ''}"
        f"{f', {s.gap_lock_text}' if s.gap_lock_text else ''} |",
    ]
    if s.oracle:
        o = s.oracle
        lines.append(
            f"| oracle vs sim truth | precision {pct(o.precision)}, recall {pct(o.recall)} "
            f"({o.true_positives} of {o.accepted} accepted truly succeeded; "
            f"{o.true_successes} of {o.judged} trials truly succeeded) |"
        )
    if s.before:
        b = s.before
        lines.append(
            f"| before acquisition: the base policy on {b.task}, prompted with the labels it never "
            f"learned ({b.episodes} held-out seeds) | "
            f"{100 * b.success_rate:.0f}% ({b.successes}/{b.episodes}) |"
        )
    if s.evaluation:
        e = s.evaluation
        checked = (
            f"; VLM completion check on: {', '.join(e.completion_checked)}"
            + (
                " (learned progress ends them only if it agrees)"
                if e.check_confirms_progress
                else ""
            )
            if e.completion_checked
            else ""
        )
        oracle = (
            ""
            if e.oracle_successes is None or e.judged_by == ORACLE
            else f"; oracle said {e.oracle_successes}"
        )
        if e.twin_truth_successes is not None:  # the xArm twin: its scene's truth, not the score
            oracle += f"; twin scene truth {e.twin_truth_successes}"
        lines.append(
            f"| end-to-end success ({e.task}, {e.episodes} held-out seeds from "
            f"{e.seeds[0] if e.seeds else '-'}"
            f"{checked}; judged by {e.judged_by}) | {100 * e.success_rate:.0f}% "
            f"({e.successes}/{e.episodes}{oracle}; {e.interval_text()}){failed_text(e)} |"
        )
        if e.undone_by_home:
            lines.append(
                f"| failed episodes whose task was done after the last step and undone by the "
                f"retreat home (sim truth) | {e.undone_by_home} |"
            )
    for r in s.retention:
        lines.append(
            f"| retention ({r.task}, {r.episodes} seeds; judged by {r.judged_by}) | "
            f"{100 * r.success_rate:.0f}% ({r.successes}/{r.episodes}; {r.interval_text()})"
            f"{failed_text(r)} |"
        )
    if s.evaluation and s.evaluation.funnel:
        lines += [
            "",
            "## Per-primitive funnel",
            "",
            "Each step's check is the simulator's done predicate right after the step "
            "(strict: a 'move to'",
            "step that ends 1.2 cm off fails its 1 cm check yet may still lead to success).",
            "",
            "| step | attempted | achieved (cumulative) | achieved right after it | ended by |",
            "|---|---|---|---|---|",
        ]
        lines += [
            f"| {f.label} | {f.attempted} | {f.succeeded} | {f.achieved} | {f.ends_text()} |"
            for f in s.evaluation.funnel
        ]
    if plots:
        lines += ["", "## Plots", ""] + [f"![{k}]({v})" for k, v in plots.items()]
    return "\n".join(lines) + "\n"


def embedded(path: Path) -> str:
    """A PNG as a data URI, so a markdown artifact shows the plot without access to the store."""
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode()
