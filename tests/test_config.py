"""Presets: `extends` starts a variant from another preset of its kind."""

from __future__ import annotations

import pytest

from insight.acquisition.skill import load_skill
from insight.config import PresetError, load_preset
from insight.settings import CONFIG_PATH_ENV


@pytest.fixture
def skills_dir(tmp_path, monkeypatch):
    d = tmp_path / "configs"
    (d / "skills").mkdir(parents=True)
    monkeypatch.setenv(CONFIG_PATH_ENV, str(d))
    return d / "skills"


def test_variant_replaces_keys_and_merges_mappings(skills_dir):
    (skills_dir / "base_skill.yaml").write_text(
        "name: base_skill\ntask: flip\nmax_trials: 40\n"
        "completion_check: {labels: [move gripper to], consecutive: 3}\n"
    )
    (skills_dir / "variant.yaml").write_text(
        "extends: base_skill\nname: variant\nmax_trials: 99\ncompletion_check: {consecutive: 1}\n"
    )
    assert load_preset("skills", "variant") == {
        "name": "variant",
        "task": "flip",
        "max_trials": 99,
        "completion_check": {"labels": ["move gripper to"], "consecutive": 1},
    }


def test_a_variant_without_a_name_does_not_take_its_parents(skills_dir):
    (skills_dir / "unnamed.yaml").write_text("extends: flip\nmax_trials: 5\n")
    assert "name" not in load_preset("skills", "unnamed")
    with pytest.raises(PresetError, match="skill preset 'unnamed': name: Field required"):
        load_skill("unnamed")


def test_extends_cycle_and_unknown_parent_are_named(skills_dir):
    (skills_dir / "a.yaml").write_text("extends: b\nname: a\n")
    (skills_dir / "b.yaml").write_text("extends: a\nname: b\n")
    with pytest.raises(PresetError, match="cycle a -> b -> a"):
        load_preset("skills", "a")
    (skills_dir / "orphan.yaml").write_text("extends: flipp\nname: orphan\n")
    with pytest.raises(PresetError, match="did you mean 'flip'"):
        load_preset("skills", "orphan")


def test_shipped_variants_keep_their_parents_settings():
    parent, variant = load_skill("drawer_close"), load_skill("drawer_close-stiff-fingers")
    assert variant.name == "drawer_close-stiff-fingers" and variant.robot == "sim-stiff-fingers"
    assert variant.completion_check == parent.completion_check
    assert variant.model_dump(exclude={"name", "robot"}) == parent.model_dump(
        exclude={"name", "robot"}
    )
    assert load_preset("robot", "sim-stiff-fingers") == {
        **load_preset("robot", "sim"),
        "finger_limit_solref": [0.002, 1.0],
    }
