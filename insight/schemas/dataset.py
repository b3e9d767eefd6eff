"""References to dataset versions and their lineage."""

from __future__ import annotations

import re
from datetime import datetime

from pydantic import BaseModel, ConfigDict, Field, field_validator

NAME_RE = re.compile(r"[a-z0-9][a-z0-9_\-]{0,63}")
REF_RE = re.compile(r"(?P<name>[^@\s]+)(?:@v?(?P<version>\d+))?")


def slug(
    text: str,
    *,
    keep: str = "a-z0-9",
    sep: str = "-",
    lower: bool = True,
    strip: bool = True,
    max_len: int | None = None,
    default: str = "",
) -> str:
    """`text` with every run of characters outside `keep` (a regex class body) replaced by `sep`:
    the one helper behind dataset names, artifact keys, run and file names."""
    out = re.sub(f"[^{keep}]+", sep, text.lower() if lower else text)
    out = (out.strip(sep) if strip else out) or default
    return out[:max_len] if max_len else out


def check_name(name: str) -> str:
    """`name` if it is a valid dataset/checkpoint name, else a ValueError saying what is allowed."""
    if not isinstance(name, str) or not NAME_RE.fullmatch(name):
        raise ValueError(
            f"malformed dataset name {name!r}: expected lowercase letters, digits, '_' or '-' "
            "(1-64 chars, starting with a letter or digit)"
        )
    return name


class DatasetRef(BaseModel):
    """`name@vN`; version None means "latest" until resolved by the store."""

    model_config = ConfigDict(frozen=True)

    name: str
    version: int | None = None

    @field_validator("name")
    @classmethod
    def _name_ok(cls, v: str) -> str:
        return check_name(v)

    @classmethod
    def parse(cls, text: str) -> DatasetRef:
        m = REF_RE.fullmatch(text.strip())
        if not m:
            raise ValueError(f"malformed dataset reference {text!r}: expected NAME or NAME@vN")
        version = m.group("version")
        return cls(name=check_name(m.group("name")), version=int(version) if version else None)

    @property
    def number(self) -> int:
        """The version number of a resolved (pinned) reference."""
        if self.version is None:
            raise ValueError(f"{self.name} is not pinned to a version")
        return self.version

    def __str__(self) -> str:
        return self.name if self.version is None else f"{self.name}@v{self.version}"


class EpisodeRef(BaseModel):
    model_config = ConfigDict(frozen=True)

    dataset: DatasetRef
    episode_index: int


class SourceFile(BaseModel):
    """A raw input (e.g. an MCAP file) that a version was built from."""

    model_config = ConfigDict(frozen=True)

    path: str
    sha256: str


class LineageRecord(BaseModel):
    """Everything needed to say where a dataset or checkpoint version came from."""

    ref: DatasetRef
    kind: str = "dataset"  # "dataset" | "checkpoint" | "report"
    parents: list[DatasetRef] = Field(default_factory=list)
    sources: list[SourceFile] = Field(default_factory=list)
    stage: str
    flow_run_id: str | None = None
    code_version: str
    config_hash: str
    content_hash: str
    created: datetime
    num_episodes: int = 0
    num_frames: int = 0
    extra: dict = Field(default_factory=dict)

    def summary(self) -> str:
        """What the version holds: a checkpoint's steps, final loss and preset; a dataset's
        counts."""
        x = self.extra
        if self.kind == "checkpoint" and "steps" in x:
            return (
                f"{x['steps']} steps, final loss {x['final_loss']:.4f}, "
                f"preset {x.get('preset', '?')}"
            )
        if self.kind == "report":
            return "report.md, summary.json, plots"
        return f"{self.num_episodes} episodes, {self.num_frames} frames"
