"""benchmarks/gpu_presets.py runs its whole code path on the CPU with a tiny pi0.5 (no GPU, no
hub): both presets build, LoRA-wrap, train and report; asking for CUDA without one fails in one
line."""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path
from types import ModuleType

import pytest
import torch

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "gpu_presets.py"
LINE = re.compile(
    r"^(?P<preset>[\w-]+): params (?P<total>[\d,]+) total, (?P<trainable>[\d,]+) trainable "
    r"\([\d.]+%\); step [\d.]+ ms; peak RSS [\d.]+ GiB$"
)


@pytest.fixture
def script(monkeypatch) -> ModuleType:
    """The script as a module (registered while it runs: its dataclasses look themselves up)."""
    spec = importlib.util.spec_from_file_location("gpu_presets", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, spec.name, module)
    spec.loader.exec_module(module)
    return module


def test_tiny_cpu_run_reports_both_presets(script, capsys):
    argv = ["--tiny", "--device", "cpu", "--steps", "2", "--batch", "2"]
    script.main([*argv, "--presets", "pi05-lora,cpu-small"])
    out = capsys.readouterr().out.splitlines()
    rows = {m["preset"]: m for m in map(LINE.match, out) if m}
    assert set(rows) == {"pi05-lora", "cpu-small"}, out
    count = {
        k: {f: int(m[f].replace(",", "")) for f in ("total", "trainable")} for k, m in rows.items()
    }
    assert 0 < count["pi05-lora"]["trainable"] < 0.01 * count["pi05-lora"]["total"]  # LoRA only
    assert count["cpu-small"]["trainable"] == count["cpu-small"]["total"]
    assert any(re.fullmatch(r"ratio step time cpu-small / pi05-lora: [\d.]+", line) for line in out)


@pytest.mark.skipif(torch.cuda.is_available(), reason="checks the message shown without CUDA")
def test_cuda_without_a_gpu_fails_in_one_line(script):
    with pytest.raises(SystemExit) as exc:
        script.main(["--device", "cuda"])
    assert "no CUDA device" in str(exc.value) and "\n" not in str(exc.value)
