"""Trials fanned out on a 2-worker Dask LocalCluster commit exactly what the default runner
commits."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from insight.acquisition.buffer import TrialBuffer
from tests.acquisition.conftest import skill_file, vlm_file


@pytest.fixture(scope="module")
def cluster_address():
    """One LocalCluster for the module: its workers keep their sim and policy between flows."""
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        yield cluster.scheduler_address


def _trials(buffer: str, where: str) -> list[tuple]:
    return [
        (r.seed, r.accepted, r.truth_success, r.verdict, r.failure_cause())
        for r in TrialBuffer(Path(buffer)).results(where)
    ]


def _episodes(buffer: str, where: str) -> list[tuple]:
    return [
        (
            e.label,
            np.stack(e.states),
            np.stack(e.actions),
            {k: np.stack(v) for k, v in e.images.items()},
        )
        for e in TrialBuffer(Path(buffer)).episodes(where)
    ]


def _same_episodes(a: list[tuple], b: list[tuple]) -> bool:
    """Same labels and trajectories up to float rounding: a worker process runs the policy's convs
    with another thread count, so sums differ in the last bits (seen: 1.5e-10 m)."""
    return len(a) == len(b) and all(
        x[0] == y[0]
        and np.allclose(x[1], y[1], atol=1e-5)
        and np.allclose(x[2], y[2], atol=1e-5)
        and x[3].keys() == y[3].keys()
        and all(np.abs(x[3][k].astype(int) - y[3][k].astype(int)).mean() < 0.5 for k in x[3])
        for x, y in zip(a, b, strict=True)
    )


@pytest.mark.parametrize(
    "case",
    [
        # every trial accepted, target 1 of 2: the second trial runs in the first wave and is
        # discarded
        dict(fp=1.0, max_trials=2, target_successes=1, offset=50_000),
        # grounded oracle, 3 trials in waves of 2 + 1: rejected trials roll back into `failed`
        dict(fp=0.0, max_trials=3, target_successes=3, offset=51_000),
    ],
)
def test_dask_commits_the_same_trials_as_the_default_runner(
    case, base_store, prefect_harness, tmp_path, cluster_address
):
    from insight.flows.acquire import acquire

    (tmp_path / "vlm").mkdir()
    vlm = vlm_file(tmp_path / "vlm", oracle_false_positive_rate=case["fp"])
    out = {}
    for runner in ("default", cluster_address):
        name = "seq" if runner == "default" else "dask"
        skill = skill_file(
            tmp_path,
            vlm=vlm,
            name=f"flip{name}{case['offset']}",
            max_trials=case["max_trials"],
            target_successes=case["target_successes"],
            trial_seed_offset=case["offset"],
        )
        out[name] = acquire(skill, store=str(base_store.root), runner=runner)
    seq, dask = out["seq"], out["dask"]
    assert (dask.trials, dask.accepted) == (seq.trials, seq.accepted)
    expected_trials = 1 if case["fp"] == 1.0 else 3
    assert seq.trials == expected_trials
    for where in ("accepted", "failed"):
        assert _trials(dask.buffer, where) == _trials(seq.buffer, where)
        assert _same_episodes(_episodes(dask.buffer, where), _episodes(seq.buffer, where))
    assert not any((Path(dask.buffer) / "staged").iterdir())  # the discarded trial left nothing
    assert (dask.acquired is None) == (seq.acquired is None) and (dask.failed is None) == (
        seq.failed is None
    )
    for a, b in ((seq.acquired, dask.acquired), (seq.failed, dask.failed)):
        if a:
            ra, rb = base_store.lineage(a), base_store.lineage(b)
            assert (ra.num_episodes, ra.num_frames, ra.extra["labels"]) == (
                rb.num_episodes,
                rb.num_frames,
                rb.extra["labels"],
            )
