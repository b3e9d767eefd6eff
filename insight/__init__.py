"""InSight: self-guided skill acquisition via steerable VLAs."""

import os as _os
from pathlib import Path as _Path

PROJECT_ROOT = _Path(__file__).resolve().parent.parent

# Offline, telemetry-free defaults; an explicit environment setting always wins.
_os.environ.setdefault("HF_HUB_OFFLINE", "1")
_os.environ.setdefault("DO_NOT_TRACK", "1")
_os.environ.setdefault("PREFECT_SERVER_ANALYTICS_ENABLED", "false")
_os.environ.setdefault("PREFECT_SERVER_UI_SHOW_PROMOTIONAL_CONTENT", "false")
_os.environ.setdefault("MUJOCO_GL", "egl")
if "PREFECT_HOME" not in _os.environ:
    _os.environ["PREFECT_HOME"] = str(PROJECT_ROOT / ".insight" / "prefect")
    try:
        _Path(_os.environ["PREFECT_HOME"]).mkdir(parents=True, exist_ok=True)
    except OSError:
        pass  # read-only checkout: Prefect reports it if it matters

__version__ = "0.1.0"
