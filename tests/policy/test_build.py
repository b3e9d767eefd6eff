"""Loading a saved policy: the shipped base's checkpoint loads as lerobot would load it, leaves no
temporary file behind, and a broken config names its file and field."""

from __future__ import annotations

import json
import shutil
import tempfile

import pytest
from lerobot.configs import PreTrainedConfig

from insight import PROJECT_ROOT
from insight.policy import build

SHIPPED = PROJECT_ROOT / "assets/bases/flip/checkpoints/pp-seg-policy/v1" / build.PRETRAINED_DIR


def test_a_checkpoint_loads_its_config_as_lerobot_does_and_leaves_no_temp_file(
    tmp_path, monkeypatch
):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # where lerobot's loader writes
    expected = PreTrainedConfig.from_pretrained(SHIPPED)
    (leaked,) = tmp_path.glob("*.json")  # what lerobot's own loader leaves behind
    leaked.unlink()

    policy, cfg = build.load_checkpoint_policy(SHIPPED, trainable=False, device="cpu")
    assert cfg == expected and policy.config.type == "film_cnn"
    assert list(tmp_path.iterdir()) == []


def test_a_config_without_a_known_policy_type_names_its_file_and_field(tmp_path):
    model = tmp_path / "model"
    shutil.copytree(SHIPPED, model)
    raw = json.loads((model / build.CONFIG_FILE).read_text())
    (model / build.CONFIG_FILE).write_text(json.dumps({**raw, "type": "film_cnm"}))
    wrong = r"model/config.json: field 'type' is 'film_cnm'.*film_cnn"
    with pytest.raises(ValueError, match=wrong):
        build.load_checkpoint_policy(model, trainable=False)
    (model / build.CONFIG_FILE).unlink()
    with pytest.raises(FileNotFoundError, match="holds no saved policy"):
        build.load_checkpoint_policy(model, trainable=False)
