"""Long stages log 'k/n, ETA' lines at most every few seconds, and always the last one."""

from __future__ import annotations

import logging

from insight.orchestration.progress import ProgressLog


def test_lines_are_throttled_and_the_last_is_always_logged(caplog):
    log = logging.getLogger("test.progress")
    caplog.set_level(logging.INFO, logger="test.progress")
    p = ProgressLog(log, "segmented demos", total=5, every_s=3600)
    for _ in range(5):
        p.advance()
    lines = [r.getMessage() for r in caplog.records]
    assert len(lines) == 1 and lines[0].startswith("segmented demos 5/5, ETA 0 s")
    caplog.clear()
    q = ProgressLog(log, "decoded files", total=3, every_s=0)
    for _ in range(3):
        q.advance()
    assert [r.getMessage().split(",")[0] for r in caplog.records] == [
        "decoded files 1/3",
        "decoded files 2/3",
        "decoded files 3/3",
    ]
