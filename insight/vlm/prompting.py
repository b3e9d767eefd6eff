"""Versioned prompt files `prompts/<role>.v<N>.txt` with `[system]` and `[user]` sections.

The prompt id (`plan.v1#<hash>`) goes into every cache key and ledger record: editing a file in
place still changes the hash, so stale cached replies are never reused.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from string import Template

PROMPT_DIR = Path(__file__).parent / "prompts"
_FILE_RE = re.compile(r"^(?P<role>[a-z_]+)\.v(?P<version>\d+)\.txt$")


@dataclass(frozen=True)
class Prompt:
    role: str
    version: str  # "v1"
    system: str
    user: Template
    sha256: str

    @property
    def id(self) -> str:
        return f"{self.role}.{self.version}#{self.sha256[:8]}"

    def render(self, **fields: str) -> str:
        """Fill the user template; a missing field is a bug, so it raises KeyError."""
        text = self.user.substitute(fields)
        return re.sub(r"\n{3,}", "\n\n", text).strip()


def available_versions(role: str) -> list[str]:
    found = [m for p in PROMPT_DIR.iterdir() if (m := _FILE_RE.match(p.name)) and m["role"] == role]
    return [f"v{n}" for n in sorted(int(m["version"]) for m in found)]


@cache
def load_prompt(role: str, version: str | None = None) -> Prompt:
    """Load a role's prompt; without a pin, the highest version on disk."""
    versions = available_versions(role)
    if not versions:
        raise FileNotFoundError(f"no prompt files for role {role!r} in {PROMPT_DIR}")
    version = version or versions[-1]
    if version not in versions:
        raise FileNotFoundError(f"prompt {role}.{version} not found (have: {', '.join(versions)})")
    raw = (PROMPT_DIR / f"{role}.{version}.txt").read_text()
    parts = re.split(r"^\[(system|user)\]\s*$", raw, flags=re.M)
    sections = dict(zip(parts[1::2], (p.strip() for p in parts[2::2]), strict=True))
    if set(sections) != {"system", "user"}:
        raise ValueError(f"{role}.{version}: expected [system] and [user] sections")
    return Prompt(
        role=role,
        version=version,
        system=sections["system"],
        user=Template(sections["user"]),
        sha256=hashlib.sha256(raw.encode()).hexdigest(),
    )
