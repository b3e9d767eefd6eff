"""The whole suite at a given size: the fast CI part (tests/reliability/test_suite.py) and the long
one (benchmarks/reliability.py) run the same families, the long one more of each plus kill -9."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tests.reliability import cases
from tests.reliability.harness import Tally
from tests.reliability.kills import concurrent_case, kill_case


#: chat replies whose failure is known and owned elsewhere: `parse_reply`
#: (insight/vlm/validation.py)
#: lets json's RecursionError out of a deeply nested reply; left out of the fast part until fixed
@dataclass
class Size:
    mcap: int = 80
    batches: int = 2
    safety: int = 150
    kills: dict[str, int] = field(default_factory=lambda: {"publish": 3})
    kill_delay_s: dict[str, float] = field(
        default_factory=lambda: {
            "publish": 1.0,
            "ingest": 4.0,
            "segment": 6.0,
            "merge": 6.0,
            "train": 12.0,
        }
    )
    concurrent: int = 1


FAST = Size()
LONG = Size(
    mcap=300,
    batches=6,
    safety=400,
    concurrent=3,
    kills={"publish": 16, "ingest": 12, "segment": 8, "merge": 8, "train": 8},
)


def run_suite(work: Path, size: Size, seed: int = 20) -> Tally:
    from tests.vlm.server import ScriptedServer

    os.environ.setdefault("OPENAI_API_KEY", "sk-reliability")
    os.environ.setdefault("GEMINI_API_KEY", "g-reliability")
    rng = np.random.default_rng(seed)
    tally = Tally()
    recs = cases.Recordings(work / "recordings")
    tally.run(cases.mcap_cases(rng, recs, work / "mcap", size.mcap))
    tally.run(
        cases.batch_case(recs, work / "batch", int(rng.integers(2**31)))
        for _ in range(size.batches)
    )
    tally.run(cases.name_cases(work / "names"))
    chat = sorted(cases.chat_replies())
    with ScriptedServer() as server:
        tally.run(cases.chat_cases(server, chat))
    tally.run(cases.safety_cases(rng, size.safety))
    tally.run(
        kill_case(stage, int(rng.integers(2**31)), work / "kill", size.kill_delay_s[stage])
        for stage, n in size.kills.items()
        for _ in range(n)
    )
    tally.run(concurrent_case(i, work / "kill") for i in range(size.concurrent))
    return tally
