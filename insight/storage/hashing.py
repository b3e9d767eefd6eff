"""Content hashes for files and directory trees, and the code/config version that keys caches."""

from __future__ import annotations

import hashlib
import subprocess
from functools import lru_cache
from pathlib import Path
from typing import Any

from insight import PROJECT_ROOT, __version__
from insight.config import config_hash


def file_sha256(path: Path, chunk: int = 1 << 20) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(chunk):
            h.update(block)
    return h.hexdigest()


def tree_sha256(root: Path, exclude: tuple[str, ...] = ("lineage.json", "README.md")) -> str:
    """Hash of relative paths and file contents, independent of mtimes and walk order."""
    h = hashlib.sha256()
    for p in sorted(q for q in Path(root).rglob("*") if q.is_file()):
        rel = p.relative_to(root).as_posix()
        if rel in exclude:
            continue
        h.update(rel.encode() + b"\0" + file_sha256(p).encode() + b"\n")
    return h.hexdigest()


@lru_cache(maxsize=1)
def code_version() -> str:
    """Git sha (with `+dirty` when the tree has changes) or the package version."""
    try:
        sha = subprocess.run(
            ["git", "-C", str(PROJECT_ROOT), "rev-parse", "--short=12", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(PROJECT_ROOT), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=5,
        ).stdout.strip()
        return f"git:{sha}{'+dirty' if dirty else ''}"
    except (OSError, subprocess.SubprocessError):
        return f"insight-{__version__}"


#: what the pipeline's steps run (relative to the project root): the package, its presets, the
#: policy plugin, the shipped bases and the dependency pins
SOURCE_PATHS = ("insight", "configs", "plugins", "assets", "pyproject.toml", "requirements.lock")


@lru_cache(maxsize=1)
def source_version() -> str:
    """Digest of the files in SOURCE_PATHS (bytecode and build metadata left out). Unlike the git
    sha, a commit that touches only docs, tests, benchmarks or scripts leaves it, and with it
    every cached step, as it was."""
    h = hashlib.sha256()
    for name in SOURCE_PATHS:
        top = PROJECT_ROOT / name
        files = [top] if top.is_file() else sorted(top.rglob("*")) if top.is_dir() else []
        for p in files:
            rel = p.relative_to(PROJECT_ROOT)
            if (
                not p.is_file()
                or p.suffix == ".pyc"
                or any(part == "__pycache__" or part.endswith(".egg-info") for part in rel.parts)
            ):
                continue
            h.update(rel.as_posix().encode() + b"\0" + file_sha256(p).encode() + b"\n")
    return f"src:{h.hexdigest()[:16]}"


def cache_version(*configs: Any) -> str:
    """A cache-key input that changes with the code and the configs a step depends on (the
    source digest, not the git sha that lineage records as `code_version`)."""
    return f"{source_version()}|{'|'.join(config_hash(c) for c in configs)}"
