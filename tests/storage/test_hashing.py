"""The source digest that keys caches: it follows what the steps run, not what the docs say."""

from __future__ import annotations

import pytest

from insight.storage import hashing


@pytest.fixture
def project(tmp_path, monkeypatch):
    for rel, text in {
        "insight/a.py": "x = 1\n",
        "configs/skills/s.yaml": "name: s\n",
        "requirements.lock": "lerobot==0.6.1\n",
        "README.md": "# readme\n",
        "docs/RESULTS.md": "figures\n",
        "tests/test_a.py": "def test(): ...\n",
    }.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    monkeypatch.setattr(hashing, "PROJECT_ROOT", tmp_path)
    yield tmp_path
    hashing.source_version.cache_clear()


def _digest() -> str:
    hashing.source_version.cache_clear()
    return hashing.source_version()


def test_the_source_digest_follows_code_configs_and_pins_only(project):
    first = _digest()
    assert first.startswith("src:") and hashing.cache_version({"k": 1}).startswith(first + "|")
    for rel in ("README.md", "docs/RESULTS.md", "tests/test_a.py"):
        (project / rel).write_text("edited\n")
    (project / "insight/__pycache__").mkdir()
    (project / "insight/__pycache__/a.cpython-312.pyc").write_bytes(b"\0")
    assert _digest() == first
    for rel in ("insight/a.py", "configs/skills/s.yaml", "requirements.lock"):
        before = _digest()
        (project / rel).write_text((project / rel).read_text() + "# changed\n")
        assert _digest() != before, rel
    before = _digest()
    (project / "configs/skills/s.yaml").rename(project / "configs/skills/t.yaml")  # same bytes
    assert _digest() != before
