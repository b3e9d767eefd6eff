"""Reliability, long part: the fast suite's families at larger size plus kill -9 at random \
moments of
ingest, segment, publish, merge and training (52 kills) and concurrent writers.

    .venv/bin/python benchmarks/reliability.py [--seed 20] [--quick]

Prints tried / ok / clean error / traceback / data loss / unsafe per family (see
tests/reliability/harness.py for what each means) and every bad case; exits 1 if there is one.
`--quick` runs the fast CI size (tests/reliability/test_suite.py).
"""

from __future__ import annotations

import argparse
import logging
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the tests package holds the cases

from tests.reliability.harness import print_counts  # noqa: E402
from tests.reliability.suite import FAST, LONG, run_suite  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=20)
    ap.add_argument("--quick", action="store_true", help="the fast CI size")
    args = ap.parse_args()
    logging.disable(logging.ERROR)  # every refused case logs; the table is the output
    started = time.monotonic()
    with tempfile.TemporaryDirectory() as tmp:
        tally = run_suite(Path(tmp), FAST if args.quick else LONG, seed=args.seed)
    print_counts(
        tally, f"reliability, {'fast' if args.quick else 'long'} part, seed {args.seed}", started
    )
    return 1 if tally.bad() else 0


if __name__ == "__main__":
    sys.exit(main())
