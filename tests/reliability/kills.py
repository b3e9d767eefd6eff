"""kill -9 a stage at a random moment, then check the store and that the stage runs again.

The child does its imports, prints `ready`, then the work; the parent kills it a random delay
after `ready` (or finds it finished). Afterwards, in this process: `store gc` and the ingest
cache prune, every version must still hash to its catalog entry, and a re-run must succeed with
nothing dropped.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from insight.storage import open_store
from tests.reliability.harness import Case, mkdir, snapshot, store_problems

REPO = Path(__file__).resolve().parents[2]
FILES, FILE_BYTES = 24, 200_000  # a publish writes ~5 MB: kills land inside it

PREFIX = "import sys; from pathlib import Path; root, work = Path(sys.argv[1]), Path(sys.argv[2])\n"
CHILD = {
    "publish": """
from insight.storage import open_store
st = open_store(root)
print("ready", flush=True)
for v in range(3):
    with st.publish("k", stage="test") as pub:
        for i in range(%d):
            (pub.path / f"f{i}.bin").write_bytes(bytes([v]) * %d)
"""  # noqa: UP031 - the child script has braces of its own
    % (FILES, FILE_BYTES),
    "ingest": """
from insight.ingest import ingest_files
print("ready", flush=True)
ingest_files([work / "in"], "k", store=root)
""",
    "segment": """
from insight.segmentation import segment_dataset
from insight.storage import open_store
from insight.vlm import load_vlm_preset, make_vlm
st = open_store(root)
vlm = make_vlm(load_vlm_preset("sim"), store=st)
print("ready", flush=True)
segment_dataset(st, "demos", "k", vlm=vlm)
""",
    "merge": """
from insight.acquisition.merge import merge_into
from insight.storage import open_store
st = open_store(root)
print("ready", flush=True)
merge_into(st, "demos", ["demos"], "k")
""",
    "train": """
from insight.policy.training import train
from insight.storage import open_store
print("ready", flush=True)
train(work / "tiny", "cpu-small", steps=6, resume=True, out="k", store=open_store(root))
""",
}


def _env() -> dict[str, str]:
    return dict(
        os.environ,
        PYTHONPATH=str(REPO),
        HF_HUB_OFFLINE="1",
        DO_NOT_TRACK="1",
        PREFECT_SERVER_ANALYTICS_ENABLED="false",
    )


def run_child(stage: str, root: Path, work: Path, delay_s: float | None) -> str:
    """Run the stage's child; SIGKILL it `delay_s` after it is ready (None: let it finish)."""
    proc = subprocess.Popen(
        [sys.executable, "-c", PREFIX + CHILD[stage], str(root), str(work)],
        cwd=REPO,
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    assert proc.stdout is not None
    if proc.stdout.readline().strip() != "ready":
        proc.wait()
        raise RuntimeError(f"{stage} child exited with {proc.returncode} before it was ready")
    if delay_s is None:
        if proc.wait(600) != 0:
            raise RuntimeError(f"{stage} child failed with exit {proc.returncode}")
        return "finished"
    time.sleep(delay_s)
    if proc.poll() is not None:
        return "finished before the kill"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    return f"killed after {delay_s:.2f} s"


def prepare(stage: str, work: Path) -> Path:
    """A store (and inputs) for `stage` under `work`; returns the store root."""
    from tests.ingest import recordings as rec

    root = work / "store"
    if stage == "ingest":
        for i in range(4):
            rec.write_insight(mkdir(work / "in") / f"d{i}.mcap", seed=i)
    if stage in ("segment", "merge"):
        from insight.ingest import ingest_files
        from insight.sim.recording import record_demos

        record_demos("pick_place", 2, mkdir(work / "demos"), seed=0)
        ingest_files([work / "demos"], "demos", store=root)
    if stage == "train":
        from tests.policy.conftest import build_dataset

        build_dataset(work / "tiny", episodes=2)
    return root


def verify(stage: str, root: Path, work: Path, before: dict[str, str]) -> tuple[str, str]:
    """After the kill: clean up, compare the store, run the stage again to the end."""
    from insight.ingest.cache import prune_cache

    st = open_store(root)
    st.gc()
    prune_cache(root)
    if problems := store_problems(st, before):
        return "data loss", "; ".join(problems)
    run_child(stage, root, work, None)
    if problems := store_problems(st, before):
        return "data loss", "after the re-run: " + "; ".join(problems)
    rec = st.lineage("k")
    if stage == "ingest" and rec.num_episodes != 4:
        return "data loss", f"the re-run published {rec.num_episodes} of 4 demos"
    if stage == "merge" and rec.num_episodes != 2 * st.lineage("demos").num_episodes:
        return "data loss", f"merged {rec.num_episodes} episodes"
    if stage == "publish" and len({f.read_bytes()[:1] for f in st.path("k").glob("f*.bin")}) != 1:
        return "data loss", "a version mixes files of two writers"
    return "ok", f"re-run published {rec.ref}"


def kill_case(stage: str, seed: int, work: Path, max_delay_s: float) -> Case:
    def run() -> tuple[str, str]:
        import numpy as np

        d = mkdir(work / f"{stage}-{seed}")
        root = prepare(stage, d)

        before = snapshot(open_store(root))
        how = run_child(stage, root, d, float(np.random.default_rng(seed).uniform(0, max_delay_s)))
        kind, detail = verify(stage, root, d, before)
        return kind, f"{how}; {detail}"

    return Case("kill", f"{stage}-{seed}", run)


def concurrent_case(seed: int, work: Path, writers: int = 4) -> Case:
    """Several processes publish one name at once: successive versions, none lost or mixed."""

    def run() -> tuple[str, str]:

        root = mkdir(work / f"concurrent-{seed}") / "store"
        procs = [
            subprocess.Popen(
                [sys.executable, "-c", PREFIX + CHILD["publish"], str(root), str(work)],
                cwd=REPO,
                env=_env(),
                stdout=subprocess.DEVNULL,
                stderr=subprocess.PIPE,
                text=True,
            )
            for _ in range(writers)
        ]
        errors = [p.communicate(timeout=300)[1] for p in procs]
        if any(p.returncode for p in procs):
            return "traceback", next(
                e for e, p in zip(errors, procs, strict=True) if p.returncode
            ).strip().splitlines()[-1]
        st = open_store(root)
        if st.versions("k") != list(range(1, 3 * writers + 1)):
            return "data loss", f"versions {st.versions('k')}"
        if problems := store_problems(st):
            return "data loss", "; ".join(problems)
        mixed = [
            v
            for v in st.versions("k")
            if len({f.read_bytes()[:1] for f in st.path(f"k@v{v}").glob("*.bin")}) != 1
        ]
        return (
            ("data loss", f"mixed versions {mixed}") if mixed else ("ok", f"{3 * writers} versions")
        )

    return Case("kill", f"concurrent-{seed}", run)
