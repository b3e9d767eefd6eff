"""YAML presets under `<config dir>/<kind>/<name>.yaml`, hashing, and a "did you mean" on typos.

Config dirs are searched in order, the first file of a name winning: the entries of
`$INSIGHT_CONFIG_PATH` (os.pathsep-separated; `insight --config-dir DIR` puts DIR first), then the
packaged `configs/`. Each dir has the packaged layout: `tasks/`, `skills/`, `ingest/`,
`policy/`, ...
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from insight import PROJECT_ROOT
from insight.settings import prepend_config_path, settings

CONFIG_ROOT = PROJECT_ROOT / "configs"


class PresetError(ValueError):
    pass


def config_dirs() -> list[Path]:
    """The search path: `INSIGHT_CONFIG_PATH` entries, then the packaged configs/."""
    return list(dict.fromkeys([*settings().config_dirs, CONFIG_ROOT]))


def prepend_config_dirs(dirs: Sequence[Path]) -> None:
    """Search `dirs` first, in this process and the ones it starts (Prefect, Dask workers)."""
    for d in dirs:
        if not Path(d).is_dir():
            raise PresetError(f"config dir {d} is not a directory")
    prepend_config_path([str(Path(d).resolve()) for d in dirs])


def preset_files(kind: str) -> dict[str, Path]:
    """name -> file of every `<dir>/<kind>/*.yaml` on the search path, in search order (the first
    dir wins a name)."""
    found: dict[str, Path] = {}
    for d in config_dirs():
        for path in sorted((d / kind).glob("*.yaml")):
            found.setdefault(path.stem, path)
    return found


def list_presets(kind: str) -> list[str]:
    return sorted(preset_files(kind))


def preset_path(kind: str, name: str, what: str | None = None) -> Path:
    """The file of preset `name`; an unknown name lists the known ones and suggests the closest."""
    files = preset_files(kind)
    if name in files:
        return files[name]
    close = difflib.get_close_matches(name, list(files), n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    searched = ", ".join(str(d / kind) for d in config_dirs())
    raise PresetError(
        f"unknown {what or kind.removesuffix('s') + ' preset'} {name!r} "
        f"(known: {', '.join(sorted(files)) or 'none'}; "
        f"searched {searched}){hint}"
    )


def load_preset(kind: str, name: str) -> dict[str, Any]:
    """Load preset `name` of `kind` from the search path, or a YAML file path.

    `extends: <preset of the same kind>` starts from that preset: its keys, with this file's
    replacing them (mappings merged key by key), so a variant states only what it changes. A
    `name` is never inherited: a variant without its own would pass for its parent (a skill's
    datasets and checkpoints are named after it)."""
    return _load_preset(kind, str(name), ())


def _load_preset(kind: str, name: str, seen: tuple[str, ...]) -> dict[str, Any]:
    if name in seen:
        chain = " -> ".join((*seen, name))
        raise PresetError(f"{kind} preset {seen[0]!r}: `extends` cycle {chain}")
    if name.endswith((".yaml", ".yml")):
        if not Path(name).is_file():
            raise PresetError(f"{kind} preset file not found: {name}")
        data = load_yaml(Path(name))
    else:
        data = load_yaml(preset_path(kind, name))
    parent = data.pop("extends", None)
    if parent is None:
        return data
    base = _load_preset(kind, str(parent), (*seen, name))
    base.pop("name", None)
    return merged(base, data)


def merged(base: Any, change: Any) -> Any:
    """`change` over `base`: mappings merged key by key (recursively), anything else replaced."""
    if not isinstance(base, dict) or not isinstance(change, dict):
        return change
    out = dict(base)
    for k, v in change.items():
        out[k] = merged(out.get(k), v)
    return out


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
        obj = dataclasses.asdict(obj)
    blob = json.dumps(obj, sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]
