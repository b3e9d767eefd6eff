"""Fault injectors shared by the reliability suite and the tests of what it found."""

from __future__ import annotations

import os
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def read_only(d: Path) -> Iterator[bool]:
    """`d` made unwritable for this process (mode 555; as root, where modes do not bind, the
    immutable attribute). Yields False where neither is possible."""
    d.chmod(0o555)
    immutable = (
        os.access(d, os.W_OK)
        and subprocess.run(["chattr", "+i", str(d)], capture_output=True).returncode == 0
    )
    try:
        yield immutable or not os.access(d, os.W_OK)
    finally:
        if immutable:
            subprocess.run(["chattr", "-i", str(d)], check=True)
        d.chmod(0o755)
