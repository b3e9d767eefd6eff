"""Flywheel flows under a real Prefect server: oracle-gated commit, merge, retry with caching."""

from __future__ import annotations

import asyncio
from pathlib import Path

import numpy as np
import pytest

from insight.storage import StoreError
from tests.acquisition.conftest import skill_file, vlm_file


def _labels(store, ref):
    return set(store.open_dataset(ref).meta.tasks.index)


def test_rejected_trial_leaves_training_data_unchanged(base_store, prefect_harness, tmp_path):
    from insight.flows.acquire import acquire

    before = base_store.versions("pick_place-primitives")
    skill = skill_file(tmp_path, vlm=vlm_file(tmp_path))  # grounded oracle, no errors
    m = acquire(skill, store=str(base_store.root))
    assert m.trials == 1 and m.accepted == 0 and m.acquired is None
    assert m.failed is not None  # kept for analysis...
    with pytest.raises(StoreError):
        base_store.resolve("flip-acquired")  # ...never as training data
    assert base_store.versions("pick_place-primitives") == before
    rec = base_store.lineage(m.failed)
    assert rec.extra["labels"] == ["rotate the block upright"]
    assert m.oracle.agreement == 1.0 and m.oracle.precision is None and m.oracle.recall is None
    assert m.vlm_calls == 3  # plan, gap proposal, oracle: recorded in this store's ledger
    assert list((base_store.root / "vlm-ledger").glob("*.jsonl"))


def test_accepted_trial_commits_and_merges(base_store, prefect_harness, tmp_path):
    from insight.flows.acquire import acquire
    from insight.flows.merge import merge

    skill = skill_file(
        tmp_path, vlm=vlm_file(tmp_path, oracle_false_positive_rate=1.0), trial_seed_offset=20_000
    )
    m = acquire(skill, store=str(base_store.root))
    assert m.accepted == 1 and m.acquired is not None
    acquired = base_store.open_dataset(m.acquired)
    assert _labels(base_store, m.acquired) == {"rotate the block upright"}
    prog = np.concatenate([np.asarray(p).reshape(-1) for p in acquired.hf_dataset["progress"]])
    assert prog[0] == 0.0 and prog.max() < 1.0 and len(prog) == acquired.meta.total_frames
    merged = merge(
        "pick_place-primitives", [m.acquired], "flip-train-test", store=str(base_store.root)
    )
    base = base_store.open_dataset("pick_place-primitives")
    out = base_store.open_dataset(merged)
    assert out.meta.total_episodes == base.meta.total_episodes + acquired.meta.total_episodes
    assert _labels(base_store, merged) == _labels(base_store, "pick_place-primitives") | {
        "rotate the block upright"
    }
    parents = {str(p) for p in base_store.lineage(merged).parents}
    assert parents == {str(base_store.resolve("pick_place-primitives")), m.acquired}


def test_keeps_checked_trains_on_the_checked_approach_too(base_store, prefect_harness, tmp_path):
    """An accepted trial's approach that the VLM's check ended joins the acquired dataset under
    its known label; the gap list and count name only the gap."""
    from insight.acquisition.buffer import TrialBuffer
    from insight.flows.acquire import acquire

    check = dict(labels=["move gripper to"], consecutive=1, check_every=1, warmup_steps=1)
    skill = skill_file(
        tmp_path,
        vlm=vlm_file(tmp_path, oracle_false_positive_rate=1.0, done_false_positive_rate=1.0),
        trial_seed_offset=21_000,
        completion_check=check,  # keeps_checked off in the preset, on by the flow's argument
    )
    m = acquire(skill, store=str(base_store.root), keeps_checked=True)
    assert m.accepted == 1 and m.acquired is not None
    [trial] = TrialBuffer(Path(m.buffer)).results("accepted")
    checked = [p for p in trial.primitives if p.ended_by == "completion_check"]
    assert [p.label for p in checked] == ["move gripper to the block"]
    rec = base_store.lineage(m.acquired)
    assert rec.extra["labels"] == ["rotate the block upright"]
    assert rec.extra["known_episodes"] == 1 and rec.extra["gap_episodes"] == 1
    assert _labels(base_store, m.acquired) == {"rotate the block upright", checked[0].label}
    frames = base_store.open_dataset(m.acquired).meta.episodes["length"]
    assert checked[0].steps in list(frames)  # every step the approach ran, as one episode


def test_checked_gaps_leave_out_a_gap_whose_step_did_not_look_done(
    base_store, prefect_harness, tmp_path
):
    """The oracle accepts the trial, but the 5-step rotation left the block lying: with
    `checked_gaps` the VLM is asked after the gap and its episode is not trained on."""
    from insight.acquisition.buffer import TrialBuffer
    from insight.flows.acquire import acquire

    skill = skill_file(
        tmp_path,
        vlm=vlm_file(tmp_path, oracle_false_positive_rate=1.0),
        trial_seed_offset=20_000,
        checked_gaps=["rotate"],
        name="flipchecked",
    )
    m = acquire(skill, store=str(base_store.root))
    assert m.accepted == 1 and m.vlm_calls == 4  # plan, proposal, the gap's check, oracle
    [trial] = TrialBuffer(Path(m.buffer)).results("accepted")
    [gap] = [p for p in trial.primitives if not p.known]
    assert gap.looked_done is False and gap.truth_done is False
    assert m.acquired is None  # nothing left to train on


def test_no_oracle_ablation_accepts_a_trial_that_ran(base_store, prefect_harness, tmp_path):
    from insight.flows.acquire import acquire

    skill = skill_file(
        tmp_path, vlm=vlm_file(tmp_path), trial_seed_offset=25_000, name="flipnooracle"
    )
    m = acquire(skill, store=str(base_store.root), oracle=False)
    assert m.accepted == 1 and m.vlm_calls == 2  # plan and gap proposal: no oracle call
    assert m.oracle.accepted == 1 and m.oracle.true_successes == 0 and m.oracle.precision == 0.0


def test_flywheel_with_no_accepted_trial_reports_the_base_policy(
    base_store, prefect_harness, tmp_path
):
    from insight.flows.flywheel import flywheel

    skill = skill_file(tmp_path, vlm=vlm_file(tmp_path), trial_seed_offset=26_000, name="flipnone")
    summary = flywheel(skill, store=str(base_store.root))
    assert (
        summary.accepted == 0
        and summary.acquired_episodes == 0
        and summary.evaluation.episodes == 1
    )
    text = (base_store.path("flipnone-report") / "report.md").read_text()
    assert "| accepted trials (oracle) | 0 |" in text and "VLM preset" in text


async def _task_states(flow_run_id) -> list[tuple[str, str]]:
    """(task run name, state name) for a flow run and its subflow runs."""
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import (
        FlowRunFilter,
        FlowRunFilterId,
        FlowRunFilterParentFlowRunId,
    )

    async with get_client() as client:
        subs = await client.read_flow_runs(
            flow_run_filter=FlowRunFilter(
                parent_flow_run_id=FlowRunFilterParentFlowRunId(any_=[flow_run_id])
            )
        )
        ids = [flow_run_id, *(r.id for r in subs)]
        trs = await client.read_task_runs(
            flow_run_filter=FlowRunFilter(id=FlowRunFilterId(any_=ids))
        )
    return [(tr.name, tr.state.name) for tr in trs]


def test_failed_stage_reruns_alone_with_earlier_stages_cached(
    base_store, prefect_harness, tmp_path
):
    from insight.flows.flywheel import flywheel

    vlm = vlm_file(tmp_path, oracle_false_positive_rate=1.0)
    broken = skill_file(
        tmp_path, vlm=vlm, trial_seed_offset=30_000, train_preset="cpu-smal", name="flipretry"
    )
    state = flywheel(broken, store=str(base_store.root), return_state=True)
    assert state.is_failed()
    assert "did you mean 'cpu-small'" in str(state.result(raise_on_failure=False))  # retrain failed
    assert base_store.versions("flipretry-train") == [1]  # acquire and merge had completed
    with pytest.raises(StoreError):
        base_store.resolve("flipretry-policy")
    fixed = skill_file(tmp_path, vlm=vlm, trial_seed_offset=30_000, name="flipretry")
    state = flywheel(fixed, store=str(base_store.root), return_state=True)
    assert state.is_completed(), state
    runs = asyncio.run(_task_states(state.state_details.flow_run_id))
    status = {n.split(" ")[0].rsplit("-", 1)[0]: s for n, s in runs}
    assert status["trial"] == "Cached" and status["merge-datasets"] == "Cached", runs
    assert status["train-policy"] == "Completed" and status["evaluate"] == "Completed", runs
    assert status["baseline"] == "Cached", (
        runs
    )  # the base policy before acquisition, from the first attempt
    assert base_store.versions("flipretry-train") == [1] and base_store.versions(
        "flipretry-policy"
    ) == [1]
    summary = state.result()
    assert summary.evaluation.episodes == 1 and [r.task for r in summary.retention] == [
        "pick_place"
    ]
    assert summary.before.episodes == 1 and [p.trials for p in summary.curve] == [0, 1]
    report = base_store.path("flipretry-report")
    assert (report / "report.md").read_text().startswith("# Flywheel report: flipretry")
    assert (report / "success_curve.png").stat().st_size > 1000 and (
        report / "funnel.png"
    ).is_file()
    assert (
        "![success vs acquisition trials](success_curve.png)" in (report / "report.md").read_text()
    )
    assert summary.train_seed == 0  # the train preset's, recorded with the checkpoint

    # another training seed (benchmarks/flywheel.py --train-seeds): same trials, a new draw
    state = flywheel(fixed, store=str(base_store.root), train_seed=4, return_state=True)
    runs = asyncio.run(_task_states(state.state_details.flow_run_id))
    status = {n.split(" ")[0].rsplit("-", 1)[0]: s for n, s in runs}
    assert status["trial"] == "Cached" and status["merge-datasets"] == "Cached", runs
    assert status["train-policy"] == "Completed", runs
    assert base_store.versions("flipretry-policy") == [1, 2]
    assert base_store.lineage("flipretry-policy@v2").extra["seed"] == 4
    assert state.result().train_seed == 4
    assert (
        "| policy training seed | 4 |"
        in (base_store.path("flipretry-report") / "report.md").read_text()
    )
