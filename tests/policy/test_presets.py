"""Presets: listed, typed, and a close-name suggestion on typos (library and CLI)."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from insight.cli.main import app
from insight.config import PresetError
from insight.policy.presets import load_policy_preset, policy_presets


def test_presets_listed_and_valid():
    names = {p.name for p in policy_presets()}
    assert {"cpu-small", "cpu-smolvla", "pi05-lora", "smolvla-lora"} <= names
    assert (
        load_policy_preset("cpu-small").needs == []
        and load_policy_preset("cpu-small").type == "film_cnn"
    )
    assert set(load_policy_preset("pi05-lora").needs) == {"gpu", "hub"}


def test_typo_suggests_close_name():
    with pytest.raises(PresetError, match="did you mean 'cpu-small'"):
        load_policy_preset("cpu-smal")


def test_cli_list_and_typo(tmp_store):
    r = CliRunner().invoke(app, ["train", "--list"])
    assert r.exit_code == 0, r.output
    assert "cpu-small" in r.output and "pi05-lora" in r.output
    r = CliRunner().invoke(app, ["train", "whatever@v1", "--preset", "pi05-lorra"])
    assert r.exit_code == 2
    assert "did you mean 'pi05-lora'" in r.output
