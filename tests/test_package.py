"""Importing the package prepares what Prefect needs on a fresh clone."""

from __future__ import annotations

import os
import subprocess
import sys


def test_import_creates_a_nested_prefect_home(tmp_path):
    """`./dev` sets PREFECT_HOME to .insight/prefect, which a fresh clone lacks; Prefect creates
    its home without parents, so the demo's temporary server could not open its database."""
    home = tmp_path / "fresh-clone" / ".insight" / "prefect"
    env = dict(os.environ, PREFECT_HOME=str(home))
    code = (
        "import insight, prefect.context, pathlib, os; "
        "print(pathlib.Path(os.environ['PREFECT_HOME']).is_dir())"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "True" and "Failed to create the Prefect home" not in out.stderr
