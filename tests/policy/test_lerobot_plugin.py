"""`film_cnn` is a LeRobot plugin (the `lerobot_policy_film_cnn` distribution): LeRobot's own
`lerobot-train` finds it by name, with no --policy.discover_packages_path, and trains on our
data."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path


def test_lerobot_train_knows_film_cnn_by_name(tiny_dataset, tmp_path):
    exe = shutil.which("lerobot-train", path=str(Path(sys.executable).parent))
    out = subprocess.run(
        [
            exe,
            "--policy.type=film_cnn",
            "--policy.device=cpu",
            "--policy.push_to_hub=false",
            "--dataset.repo_id=insight/tiny",
            f"--dataset.root={tiny_dataset}",
            "--steps=2",
            "--batch_size=2",
            "--num_workers=0",
            "--save_checkpoint=false",
            "--wandb.enable=false",
            f"--output_dir={tmp_path / 'run'}",
        ],
        cwd=tmp_path,
        env=dict(os.environ, HF_HUB_OFFLINE="1"),
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    assert "End of training" in out.stderr and "Traceback" not in out.stderr


def test_lerobot_info_runs_clean():
    """LeRobot's environment report (it crashed while torchcodec found no FFmpeg libraries)."""
    exe = shutil.which("lerobot-info", path=str(Path(sys.executable).parent))
    out = subprocess.run(
        [exe],
        env=dict(os.environ, HF_HUB_OFFLINE="1"),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    assert "LeRobot version" in out.stdout and "Traceback" not in out.stdout + out.stderr
