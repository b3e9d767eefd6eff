"""benchmarks/acquisition_draws.py: draw k is the skill with only its VLM seed and trial seeds
moved, and draw 0 is the skill as the flywheel runs it (same trial version, same buffer)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from insight.acquisition.skill import load_skill
from insight.flows.common import trial_version
from insight.vlm.config import load_vlm_preset

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "acquisition_draws.py"


def _script():
    spec = importlib.util.spec_from_file_location("acquisition_draws", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_draw_moves_only_the_vlm_seed_and_the_trial_seeds(tmp_path):
    script = _script()
    skill = load_skill("twist")
    for k in (0, 3):
        drawn = load_skill(script.draw_presets("twist", k, tmp_path))
        assert drawn.name == skill.name and drawn.task == skill.task
        assert drawn.trial_seed_offset == skill.trial_seed_offset + script.SEED_STRIDE * k
        vlm, base = load_vlm_preset(drawn.vlm), load_vlm_preset(skill.vlm)
        assert vlm.sim.seed == k
        assert vlm.model_dump(exclude={"sim": {"seed"}}) == base.model_dump(
            exclude={"sim": {"seed"}}
        )
        skip = {"vlm", "trial_seed_offset"}
        assert drawn.model_dump(exclude=skip) == skill.model_dump(exclude=skip)
        if k == 0:  # the standard run's trials: the flywheel's cache and buffer are reused
            assert trial_version(drawn) == trial_version(skill)
        else:
            assert trial_version(drawn) != trial_version(skill)
