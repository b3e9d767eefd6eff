"""A small but real base pipeline: scripted pick-and-place demos -> MCAP -> ingest -> segment ->
a cpu-small policy trained for a few steps. Built once per session (the policy is poor on
purpose: the acquisition tests check the loop's mechanics, not the policy's skill)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from insight.storage import Store, open_store

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def base_store(tmp_path_factory) -> Store:
    from insight.ingest.pipeline import ingest_files
    from insight.policy.training import train
    from insight.segmentation import segment_dataset
    from insight.sim.recording import record_demos
    from insight.vlm import load_vlm_preset, make_vlm

    root = tmp_path_factory.mktemp("acq")
    store = open_store(root / "store")
    record_demos("pick_place", 2, root / "demos")
    ingest_files([root / "demos"], "pick_place-demos", store=store)
    vlm = make_vlm(load_vlm_preset("sim"), store=store)
    segment_dataset(store, "pick_place-demos", "pick_place-primitives", method="vlm", vlm=vlm)
    train("pick_place-primitives", "cpu-small", steps=2, store=store)
    return store


def skill_file(tmp_path: Path, **fields) -> str:
    """A flip skill YAML with tiny budgets (+ overrides); returns its path."""
    data = yaml.safe_load((ROOT / "configs" / "skills" / "flip.yaml").read_text())
    data.update(
        max_trials=1,
        target_successes=1,
        eval_episodes=1,
        retention_episodes=1,
        retrain_steps=2,
        max_primitive_steps=5,
    )
    data.update(fields)
    path = tmp_path / f"skill-{abs(hash(repr(sorted(fields.items()))))}.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def vlm_file(tmp_path: Path, **sim) -> str:
    """A `sim` VLM preset with the given error model (e.g. an oracle that accepts everything)."""
    path = tmp_path / "vlm.yaml"
    path.write_text(yaml.safe_dump({"type": "sim", "sim": {"seed": 0, **sim}}))
    return str(path)
