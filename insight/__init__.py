"""InSight: self-guided skill acquisition via steerable VLAs."""

import logging as _logging
import os as _os
from pathlib import Path as _Path

PROJECT_ROOT = _Path(__file__).resolve().parent.parent

# Offline, telemetry-free defaults; an explicit environment setting always wins.
_os.environ.setdefault("HF_HUB_OFFLINE", "1")
_os.environ.setdefault("DO_NOT_TRACK", "1")
_os.environ.setdefault("PREFECT_SERVER_ANALYTICS_ENABLED", "false")
_os.environ.setdefault("PREFECT_SERVER_UI_SHOW_PROMOTIONAL_CONTENT", "false")
_os.environ.setdefault("MUJOCO_GL", "egl")
_os.environ.setdefault("SVT_LOG", "1")  # the AV1 encoder logs every episode at info level otherwise
# a loaded 2-core machine can take longer than Prefect's default to start its ephemeral server
_os.environ.setdefault("PREFECT_SERVER_EPHEMERAL_STARTUP_TIMEOUT_SECONDS", "180")
# Prefect creates its home without parents, so on a fresh clone (no .insight/ yet) its sqlite
# database cannot open and the temporary server never starts: create it, whoever set it.
_os.environ.setdefault("PREFECT_HOME", str(PROJECT_ROOT / ".insight" / "prefect"))
try:
    _Path(_os.environ["PREFECT_HOME"]).expanduser().mkdir(parents=True, exist_ok=True)
except OSError:
    pass  # read-only location: Prefect reports it if it matters

# torchcodec is installed with lerobot but needs system FFmpeg; lerobot falls back to PyAV and
# says so with a full traceback on every dataset open. PyAV is the decoder we rely on.
_logging.getLogger("lerobot.utils.import_utils").setLevel(_logging.ERROR)

__version__ = "0.1.0"
