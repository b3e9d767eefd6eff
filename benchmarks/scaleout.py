"""Scale-out benchmark: flywheel trials per minute on 1 and 2 Dask worker processes.

    python benchmarks/scaleout.py [--trials 8] [--steps 20] [--skill flip]

Builds a small base (scripted pick-and-place demos -> ingest -> segment -> a cpu-small policy
trained for a few steps) in a temporary store, then for each worker count starts a LocalCluster
(processes, one thread each), warms every worker (sim built, checkpoint loaded) with one wave,
and times `acquire` over `--trials` fresh seeds with a grounded oracle (every trial runs). Prints
warm trials/minute, the cold figure (cluster start + warm-up included) and the 2-vs-1 ratio.
All trials share this machine's cores with whatever else runs: the ratio is only as good as the
free cores.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import yaml

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("MUJOCO_GL", "egl")

ROOT = Path(__file__).resolve().parents[1]


def base_store(root: Path):
    from insight.ingest.pipeline import ingest_files
    from insight.policy.training import train
    from insight.segmentation import segment_dataset
    from insight.sim.recording import record_demos
    from insight.storage import open_store
    from insight.vlm import load_vlm_preset, make_vlm

    st = open_store(root / "store")
    record_demos("pick_place", 2, root / "demos")
    ingest_files([root / "demos"], "pick_place-demos", store=st)
    segment_dataset(
        st,
        "pick_place-demos",
        "pick_place-primitives",
        method="vlm",
        vlm=make_vlm(load_vlm_preset("sim"), store=st),
    )
    train("pick_place-primitives", "cpu-small", steps=2, store=st)
    return st


def skill_yaml(root: Path, skill: str, name: str, trials: int, offset: int, steps: int) -> str:
    data = yaml.safe_load((ROOT / "configs" / "skills" / f"{skill}.yaml").read_text())
    vlm = root / "vlm-grounded.yaml"
    vlm.write_text(yaml.safe_dump({"type": "sim", "sim": {"seed": 0}}))
    data.update(
        name=name,
        max_trials=trials,
        target_successes=trials + 1,
        trial_seed_offset=offset,
        max_primitive_steps=steps,
        vlm=str(vlm),
    )
    path = root / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def measure(
    st, root: Path, skill: str, workers: int, trials: int, steps: int
) -> tuple[float, float, float]:
    """(warm trials/min, cold trials/min incl. cluster start and warm-up, mean seconds a trial
    ran)."""
    from distributed import LocalCluster

    from insight.flows.acquire import acquire

    t0 = time.perf_counter()
    with LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cl:
        warm = skill_yaml(root, skill, f"warm{workers}", workers, 70_000 + 1000 * workers, steps)
        acquire(warm, store=str(st.root), runner=cl.scheduler_address)
        t1 = time.perf_counter()
        timed = skill_yaml(root, skill, f"timed{workers}", trials, 80_000, steps)
        m = acquire(timed, store=str(st.root), runner=cl.scheduler_address)
        t2 = time.perf_counter()
    assert m.trials == trials, m
    return (
        60 * trials / (t2 - t1),
        60 * (trials + workers) / (t2 - t0),
        (m.vlm_s + m.exec_s) / trials,
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=8)
    ap.add_argument("--steps", type=int, default=20, help="max steps per policy primitive")
    ap.add_argument("--skill", default="flip")
    a = ap.parse_args()
    from prefect.testing.utilities import prefect_test_harness

    with tempfile.TemporaryDirectory() as tmp, prefect_test_harness(server_startup_timeout=120):
        root = Path(tmp)
        st = base_store(root)
        rates = {n: measure(st, root, a.skill, n, a.trials, a.steps) for n in (1, 2)}
    print(
        f"\n{a.trials} trials of {a.skill} per run, {os.cpu_count()} CPU(s), "
        f"load {os.getloadavg()[0]:.1f}"
    )
    for n, (warm, cold, per_trial) in rates.items():
        print(
            f"{n} worker(s): {warm:6.1f} trials/min warm   {cold:6.1f} trials/min cold "
            f"(cluster start + warm-up)   {per_trial:5.2f} s in a trial"
        )
    print(f"ratio 2/1: {rates[2][0] / rates[1][0]:.2f} warm, {rates[2][1] / rates[1][1]:.2f} cold")


if __name__ == "__main__":
    main()
