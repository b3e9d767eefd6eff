"""YAML presets under `configs/<kind>/<name>.yaml`, hashing, and a "did you mean" on typos."""

from __future__ import annotations

import difflib
import hashlib
import json
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from insight import PROJECT_ROOT

CONFIG_ROOT = PROJECT_ROOT / "configs"


class PresetError(ValueError):
    pass


def list_presets(kind: str) -> list[str]:
    return sorted(p.stem for p in (CONFIG_ROOT / kind).glob("*.yaml"))


def load_preset(kind: str, name: str) -> dict[str, Any]:
    """Load `configs/<kind>/<name>.yaml` (or a YAML file path); an unknown name suggests the closest one."""
    if str(name).endswith((".yaml", ".yml")):
        if not Path(name).is_file():
            raise PresetError(f"{kind} preset file not found: {name}")
        return load_yaml(Path(name))
    path = CONFIG_ROOT / kind / f"{name}.yaml"
    if not path.is_file():
        known = list_presets(kind)
        close = difflib.get_close_matches(name, known, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise PresetError(f"unknown {kind} preset {name!r} (known: {', '.join(known) or 'none'}){hint}")
    return load_yaml(path)


def load_yaml(path: Path) -> dict[str, Any]:
    try:
        data = yaml.safe_load(Path(path).read_text())
    except yaml.YAMLError as e:
        raise PresetError(f"{path}: invalid YAML: {e}") from e
    if not isinstance(data, dict):
        raise PresetError(f"{path}: expected a mapping at the top level, got {type(data).__name__}")
    return data


def first_error(e: ValidationError, top: str) -> str:
    """`loc: message` of a pydantic error's first entry, for one-line config errors."""
    err = e.errors()[0]
    return f"{'.'.join(str(x) for x in err['loc']) or top}: {err['msg']}"


def config_hash(obj: Any) -> str:
    """Stable short hash of a JSON-able config (pydantic models and dataclasses welcome)."""
    if hasattr(obj, "model_dump"):
        obj = obj.model_dump(mode="json")
    elif hasattr(obj, "__dataclass_fields__"):
        import dataclasses

        obj = dataclasses.asdict(obj)
    blob = json.dumps(obj, sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]
