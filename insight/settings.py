"""The one reader of InSight's environment variables (pydantic-settings, prefix `INSIGHT_`).

    INSIGHT_HOME             store root: a directory or `s3://bucket/prefix`
                             (default .insight/store)
    INSIGHT_CACHE            local cache of object-store versions (default ~/.cache/insight)
    INSIGHT_CONFIG_PATH      extra preset directories searched before configs/
                             (os.pathsep-separated)
    INSIGHT_API_AUTH_STRING  auth string of a running `insight up` server

VLM API keys are read from the variable a VLM preset names (`key_env`), through `secret()`, as
`SecretStr` so they never print. Variables meant for third-party libraries (`PREFECT_*`,
`MUJOCO_GL`, `HF_*`) are theirs: `insight/__init__.py` only sets their defaults.
Settings are read on each call, so a changed environment (a test, `--config-dir`) takes effect.
"""

from __future__ import annotations

import os
from pathlib import Path

from pydantic import Field, SecretStr
from pydantic_settings import BaseSettings, SettingsConfigDict

from insight import PROJECT_ROOT

CONFIG_PATH_ENV = "INSIGHT_CONFIG_PATH"
DEFAULT_STORE = PROJECT_ROOT / ".insight" / "store"


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="INSIGHT_", extra="ignore")

    home: str | None = Field(default=None, description="store root (directory or s3:// URL)")
    cache: str = Field(default="~/.cache/insight", description="local cache of remote stores")
    config_path: str = Field(default="", description="extra preset directories, os.pathsep-joined")
    api_auth_string: SecretStr | None = Field(
        default=None, description="auth string of a running `insight up` server"
    )

    @property
    def cache_dir(self) -> Path:
        return Path(self.cache).expanduser()

    @property
    def config_dirs(self) -> list[Path]:
        return [Path(d).expanduser().resolve() for d in self.config_path.split(os.pathsep) if d]

    def store_root(self, root: str | Path | None = None) -> str | Path:
        """The store root to open: the one given, else INSIGHT_HOME, else the project default."""
        return root or self.home or DEFAULT_STORE


def settings() -> Settings:
    return Settings()


def secret(env_var: str) -> SecretStr | None:
    """A secret (an API key) from the variable a preset names; None when unset or blank."""
    value = os.environ.get(env_var, "").strip()
    return SecretStr(value) if value else None


def prepend_config_path(dirs: list[str]) -> None:
    """Search `dirs` first, in this process and the ones it starts (Prefect, Dask workers)."""
    old = [d for d in settings().config_path.split(os.pathsep) if d]
    os.environ[CONFIG_PATH_ENV] = os.pathsep.join([*dirs, *old])
