"""Issue 20's reliability suite, fast part (runs in CI): a seeded set of bad MCAPs, names and
paths, hostile chat replies, adversarial action streams against the fake xArm and kill -9 during
publish; the counts are printed, and no case may end in a traceback, data loss or an unsafe
command. `benchmarks/reliability.py` runs the long part."""

from __future__ import annotations

import time

from tests.reliability.harness import print_counts
from tests.reliability.suite import FAST, run_suite


def test_fast_reliability_suite(tmp_path):
    started = time.monotonic()
    tally = run_suite(tmp_path, FAST)
    print_counts(tally, "reliability suite, fast part", started)
    c = tally.counts()
    assert sum(c.values()) >= 250
    assert not tally.bad(), "\n".join(tally.bad())
