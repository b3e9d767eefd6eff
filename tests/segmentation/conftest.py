"""Fixtures for segmentation tests: configs, the offline `sim` VLM, synthetic demos."""

from __future__ import annotations

import numpy as np
import pytest

from tests.segmentation.factory import pick_place_phases, pick_place_spec, synth_demo


@pytest.fixture
def cfg():
    from insight.segmentation import load_config

    return load_config()


@pytest.fixture
def sim_vlm(tmp_path):
    """The real offline `sim` backend, told the synthetic task's spec by instruction."""
    from insight.vlm import load_vlm_preset, make_vlm

    spec = pick_place_spec()
    return make_vlm(load_vlm_preset("sim"), task_lookup=lambda _instruction: spec)


def demos(n: int, seed: int = 0, **kw):
    rng = np.random.default_rng(seed)
    return [synth_demo(pick_place_phases(rng, **kw), rng) for _ in range(n)]
