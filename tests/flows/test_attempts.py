"""A retried flow run's wall time counts every attempt (the flywheel report's "wall time")."""

from __future__ import annotations

import time

from prefect import flow

from insight.orchestration.runs import earlier_attempts_s

ATTEMPT_S = 1.5


def test_earlier_attempts_count_after_a_retry(prefect_harness):
    seen: list[float] = []

    @flow(retries=1, retry_delay_seconds=0)
    def flaky() -> float:
        seen.append(earlier_attempts_s())
        if len(seen) == 1:
            time.sleep(ATTEMPT_S)
            raise ConnectionError("dropped on the first attempt")
        return seen[-1]

    assert flaky() >= ATTEMPT_S
    assert seen[0] == 0.0  # the first attempt has none before it


def test_no_earlier_attempts_outside_prefect():
    assert earlier_attempts_s() == 0.0
