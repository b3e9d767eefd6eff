"""Operator hooks between trials: a human resets the real scene and may override the oracle.

The flywheel calls `confirm_reset(i)` before trial `i` (False = mark the trial invalid, do not
run or count it) and `override_verdict(v)` after the oracle (None = keep the oracle's verdict;
a returned verdict replaces it and should be recorded in lineage as an operator override).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, runtime_checkable

from insight.schemas import OracleVerdict


@runtime_checkable
class Operator(Protocol):
    def confirm_reset(self, trial_index: int) -> bool: ...

    def override_verdict(self, verdict: OracleVerdict) -> OracleVerdict | None: ...


class AutoOperator:
    """Sim: the environment resets itself and the oracle's verdict stands."""

    def confirm_reset(self, trial_index: int) -> bool:
        return True

    def override_verdict(self, verdict: OracleVerdict) -> OracleVerdict | None:
        return None


class CliOperator:
    """Terminal prompts. `ask(prompt) -> answer` defaults to `input`."""

    def __init__(self, ask: Callable[[str], str] = input) -> None:
        self._ask = ask

    def confirm_reset(self, trial_index: int) -> bool:
        while True:
            a = self._ask(
                f"Trial {trial_index}: reset the scene, then Enter (or 'x' = invalid trial): "
            )
            if a.strip().lower() in ("", "y", "yes"):
                return True
            if a.strip().lower() in ("x", "n", "no", "invalid"):
                return False

    def override_verdict(self, verdict: OracleVerdict) -> OracleVerdict | None:
        said = "success" if verdict.completed else "failure"
        while True:
            a = (
                self._ask(
                    f"Oracle says {said} ({verdict.reasoning}). Enter = keep, 's' = success, "
                    "'f' = failure: "
                )
                .strip()
                .lower()
            )
            if a == "":
                return None
            if a in ("s", "f"):
                why = self._ask("Reason (optional): ").strip()
                return OracleVerdict(
                    completed=a == "s", reasoning=f"operator override: {why}".rstrip(": ")
                )


def make_operator(name: str) -> Operator:
    """ "auto" for the simulator, "cli" for a person at the terminal next to the robot."""
    operators = {"auto": AutoOperator, "cli": CliOperator}
    if name not in operators:
        raise ValueError(f"unknown operator {name!r}; expected one of {sorted(operators)}")
    return operators[name]()
