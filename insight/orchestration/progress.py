"""Periodic "k/n, ETA" lines for long flow stages: what Prefect's logs and a piped terminal show
where no progress bar is drawn (a terminal also gets a rich bar from the stage itself)."""

from __future__ import annotations

import logging
import time


class ProgressLog:
    def __init__(
        self,
        log: logging.Logger | logging.LoggerAdapter,
        what: str,
        total: int,
        every_s: float = 10.0,
    ) -> None:
        self.log, self.what, self.total, self.every_s = log, what, total, every_s
        self.done = 0
        self.t0 = self.last = time.perf_counter()

    def advance(self, n: int = 1) -> None:
        self.done += n
        now = time.perf_counter()
        if now - self.last < self.every_s and self.done < self.total:
            return
        self.last = now
        left = (now - self.t0) / self.done * (self.total - self.done)
        self.log.info("%s %d/%d, ETA %.0f s", self.what, self.done, self.total, left)
