"""Errors that reject one input file; the message always names the file, and the channel and time
where known, so a user can open the recording at that spot."""

from __future__ import annotations

from pathlib import Path


class IngestError(ValueError):
    """One file cannot be ingested as-is (bad input, not a bug): it is reported and skipped."""

    def __init__(
        self,
        file: str | Path,
        what: str,
        *,
        channel: str | None = None,
        time_s: float | None = None,
    ) -> None:
        self.file, self.channel, self.time_s, self.what = str(file), channel, time_s, what
        where = "".join(
            [f" {channel}" if channel else "", f" at t={time_s:.3f}s" if time_s is not None else ""]
        )
        super().__init__(f"{Path(file).name}:{where + ':' if where else ''} {what}")


class IngestFailed(ValueError):
    """The run as a whole failed (no good file, or --strict with a bad one); nothing was
    published."""

    def __init__(self, message: str, report=None) -> None:
        super().__init__(message)
        self.report = report  # the per-file IngestReport, for the caller to show
