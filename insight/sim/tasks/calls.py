"""The `{name: params}` call syntax of task files, shared by the schema (`config.py`) and the
predicate, gap-motion and script libraries it checks names against."""

from __future__ import annotations

from typing import Any


def split_call(spec: Any, library: dict, what: str) -> tuple[str, Any]:
    """`{name: params}` -> (name, params), checking the name is in `library`."""
    if not isinstance(spec, dict) or len(spec) != 1:
        raise ValueError(f"{what} must be a single-key mapping {{name: {{params}}}}, got {spec!r}")
    ((name, params),) = spec.items()
    if name not in library:
        raise ValueError(f"unknown {what} {name!r} (known: {', '.join(sorted(library))})")
    if params is None:
        params = {}
    if not isinstance(params, (dict, list)):
        raise ValueError(f"{what} {name!r} parameters must be a mapping, got {params!r}")
    return name, params
