"""Third-party noise off by default (`insight --verbose` keeps it): progress bars of `datasets`
and LeRobot's dataset tools, FFmpeg's muxer notes, PEFT's version FutureWarning and LeRobot's
"no accelerated backend" / device fallback lines. Our own progress and warnings stay."""

from __future__ import annotations

import logging
import os
import warnings

#: messages of other libraries' loggers that say nothing a user can act on here
_NOISE = ("No accelerated backend detected", "is not available. Switching to 'cpu'")


class _DropNoise(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return not any(n in record.getMessage() for n in _NOISE)


def silence_third_party() -> None:
    os.environ.setdefault("HF_DATASETS_DISABLE_PROGRESS_BARS", "1")  # inherited by flow workers
    os.environ.setdefault("TQDM_DISABLE", "1")
    warnings.filterwarnings("ignore", category=FutureWarning, module=r"peft(\.|$)")
    # LeRobot re-enables `datasets` bars, which then warns that our setting above wins
    warnings.filterwarnings("ignore", message="Cannot enable progress bars", category=UserWarning)
    for name in ("", "lerobot.configs.policies"):
        logging.getLogger(name).addFilter(_DropNoise())
    try:  # heavy: av (~150 ms), not needed by `insight sim tasks` and the like
        import av.logging
    except ImportError:  # no video stack installed: nothing to quiet
        return
    av.logging.set_level(av.logging.ERROR)  # libav's own level: muxer notes ("second pass") go
    # LeRobot's video helpers end with `restore_default_callback()`, which puts libav back at its
    # default (info) level, so the next concatenation's "second pass" note printed again
    if not getattr(av.logging.restore_default_callback, "_insight_quiet", False):
        restore = av.logging.restore_default_callback

        def restore_quietly() -> None:
            restore()
            av.logging.set_level(av.logging.ERROR)

        restore_quietly._insight_quiet = True  # type: ignore[attr-defined]  # a marker attribute
        av.logging.restore_default_callback = restore_quietly
