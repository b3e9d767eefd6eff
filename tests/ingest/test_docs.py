"""docs/INGEST.md names every profile key, and its examples are valid profiles."""

from __future__ import annotations

import re
import typing
from pathlib import Path

import yaml
from pydantic import BaseModel

from insight.ingest.profile import Profile

DOC = (Path(__file__).resolve().parents[2] / "docs" / "INGEST.md").read_text()


def _models(model: type[BaseModel], seen: set) -> None:
    """`model` and every profile model reachable through its fields (lists, dicts and optionals
    too)."""
    if model in seen:
        return
    seen.add(model)
    for field in model.model_fields.values():
        stack = [field.annotation]
        while stack:
            t = stack.pop()
            if isinstance(t, type) and issubclass(t, BaseModel):
                _models(t, seen)
            stack += typing.get_args(t)


def test_every_profile_key_is_documented():
    models: set = set()
    _models(Profile, models)
    missing = [
        f"{m.__name__}.{name}"
        for m in models
        for name in m.model_fields
        if not re.search(rf"`([\w<>]+\.)*{name}`", DOC)
    ]
    assert len(models) >= 10 and not missing


def test_examples_are_valid_profiles():
    blocks = re.findall(r"```yaml\n(.*?)```", DOC, flags=re.S)
    profiles = [
        Profile.model_validate({"name": f"example{i}", **yaml.safe_load(b)})
        for i, b in enumerate(blocks)
    ]
    assert {p.action.source for p in profiles} == {"command", "target_pose", "pose_delta"}
    assert {c.format for p in profiles for c in p.cameras.streams.values()} == {
        "compressed",
        "raw",
        "bytes",
    }
    assert len(profiles) == 4
