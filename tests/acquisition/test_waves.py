"""Trial scheduling and settling without Prefect: waves, the target, invalid resets, failures
shown."""

from __future__ import annotations

from insight.acquisition.buffer import TrialBuffer
from insight.acquisition.trial import PrimitiveRecord, TrialResult
from insight.acquisition.waves import FAILED_SHOWN, TrialSchedule, settle
from insight.schemas import GapProposal, OracleVerdict


def result(seed: int, ok: bool, dz: float = 0.05) -> TrialResult:
    gap = PrimitiveRecord(
        label="lift upward",
        known=False,
        ended_by="done",
        steps=3,
        proposal=GapProposal(axis="dz", signed_magnitude_m=dz),
    )
    return TrialResult(
        seed=seed, primitives=[gap], verdict=OracleVerdict(completed=ok, reasoning="r")
    )


def test_waves_fill_the_slots_in_seed_order_and_stop_at_the_budget():
    s = TrialSchedule(max_trials=5, target=10, seed_offset=100)
    assert s.next_wave(2, lambda i: True) == [(0, 100), (1, 101)]
    assert s.next_wave(2, lambda i: True) == [(2, 102), (3, 103)]
    assert s.next_wave(2, lambda i: True) == [(4, 104)]
    assert not s.more() and s.next_wave(2, lambda i: True) == []


def test_an_invalid_reset_uses_its_seed_but_does_not_run():
    s = TrialSchedule(max_trials=4, target=10, seed_offset=0)
    skipped: list[tuple[int, int]] = []
    wave = s.next_wave(2, lambda i: i != 1, lambda i, seed: skipped.append((i, seed)))
    assert wave == [(0, 0), (2, 2)] and skipped == [(1, 1)]


def test_the_target_ends_the_schedule_and_progress_reads_it():
    s = TrialSchedule(max_trials=10, target=2, seed_offset=0)
    for seed, ok in [(0, True), (1, False)]:
        s.next_wave(1, lambda i: True)
        s.add(result(seed, ok))
    assert s.accepted == 1 and s.more()
    # one accepted in two trials: two more trials for the last one, at 30 s a trial
    assert s.progress(60.0) == "accepted 1/2, ETA 1 min (at most 8 more trials)"
    s.next_wave(1, lambda i: True)
    s.add(result(2, True))
    assert s.enough() and not s.more()


def test_failure_aware_shows_the_latest_rejected_attempts_per_gap():
    s = TrialSchedule(max_trials=20, target=20, seed_offset=0, failure_aware=True)
    for seed in range(FAILED_SHOWN + 2):
        s.add(result(seed, ok=False, dz=0.01 * (seed + 1)))
    s.add(result(99, ok=True))  # accepted trials teach nothing here
    shown = s.shown_failures()
    assert shown is not None and list(shown) == ["lift upward"]
    assert [round(a.signed_magnitude_m, 2) for a in shown["lift upward"]] == [
        0.01 * (k + 1) for k in range(2, FAILED_SHOWN + 2)
    ]
    assert TrialSchedule(max_trials=1, target=1, seed_offset=0).shown_failures() is None


class Overrule:
    def confirm_reset(self, trial_index: int) -> bool:
        return True

    def override_verdict(self, verdict: OracleVerdict) -> OracleVerdict | None:
        return OracleVerdict(completed=False, reasoning="the block fell after the check")


class Keep(Overrule):
    def override_verdict(self, verdict: OracleVerdict) -> OracleVerdict | None:
        return None


def test_settle_keeps_the_oracle_unless_the_operator_overrides_and_records_it(tmp_path):
    buf = TrialBuffer(tmp_path)
    r = result(7, ok=True)
    buf.stage(r, [])
    assert settle(r, Keep(), buf) is r
    over = settle(r, Overrule(), buf)
    assert not over.accepted and over.operator_override
    staged = TrialResult.model_validate_json(
        (tmp_path / "staged" / "seed-0000007" / "trial.json").read_text()
    )
    assert staged.operator_override and not staged.accepted


def test_a_robot_fault_ends_the_schedule():
    s = TrialSchedule(max_trials=10, target=5, seed_offset=0)
    s.next_wave(1, lambda i: True)
    s.add(result(0, ok=True))
    s.next_wave(1, lambda i: True)
    s.add(TrialResult(seed=1, error="XArmError: the connection was closed", halted=True))
    assert s.halted and not s.more() and s.accepted == 1
