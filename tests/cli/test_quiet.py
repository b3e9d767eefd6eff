"""Quiet by default: LeRobot's video concatenation and its progress-bar toggling print nothing."""

from __future__ import annotations

import subprocess
import sys

SCRIPT = r"""
import sys
from pathlib import Path
import numpy as np
from PIL import Image
if sys.argv[1] == "quiet":
    from insight.cli.quiet import silence_third_party
    silence_third_party()
from lerobot.datasets.video_utils import concatenate_video_files, encode_video_frames
from datasets.utils import enable_progress_bars
out = Path(sys.argv[2])
frames = out / "frames"
frames.mkdir()
for i in range(4):
    Image.fromarray(np.full((64, 64, 3), 40 * i, np.uint8)).save(frames / f"frame-{i:06d}.png")
encode_video_frames(frames, out / "a.mp4", fps=10)
for k in range(2):  # the second call follows LeRobot's restore of libav's default logging
    concatenate_video_files([out / "a.mp4", out / "a.mp4"], out / f"c{k}.mp4")
enable_progress_bars()
print("ok")
"""


def _run(mode: str, tmp_path) -> str:
    (tmp_path / mode).mkdir()
    r = subprocess.run(
        [sys.executable, "-c", SCRIPT, mode, str(tmp_path / mode)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0 and "ok" in r.stdout, r.stderr[-2000:]
    return r.stderr


def test_muxer_notes_and_progress_bar_warnings_are_silenced(tmp_path):
    loud = _run("loud", tmp_path)
    assert "Starting second pass" in loud  # the noise exists without the quiet mode...
    quiet = _run("quiet", tmp_path)
    assert "Starting second pass" not in quiet and "Cannot enable progress bars" not in quiet, (
        quiet[-2000:]
    )
