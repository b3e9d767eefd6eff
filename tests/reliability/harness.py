"""Run bad inputs and faults as cases and sort each outcome into one kind.

- ok: the input was fine (or the fault harmless) and the result is right
- clean: refused with a one-line error that says what is wrong (the exception types users get)
- traceback: any other exception, a CLI exit other than 0/2, or a hang
- data loss: a published version changed or vanished, or a good input was dropped
- unsafe: a command left the box or the caps, or bad values (NaN, out-of-bounds) got through

A case is a name and a function returning the kind (and a detail); `Tally` runs them.
"""

from __future__ import annotations

import sys
import time
import traceback
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

KINDS = ("ok", "clean", "traceback", "data loss", "unsafe")
BAD = ("traceback", "data loss", "unsafe")


@dataclass
class Case:
    family: str
    name: str
    run: Callable[[], tuple[str, str]]  # -> (kind, detail)


@dataclass
class Tally:
    results: list[tuple[Case, str, str]] = field(default_factory=list)

    def run(self, cases: Iterable[Case], *, expected: tuple[type[BaseException], ...] = ()) -> None:
        for case in cases:
            try:
                kind, detail = case.run()
            except expected as e:
                kind, detail = clean_or_traceback(e)
            except Exception as e:  # noqa: BLE001 - that is what is being counted
                kind, detail = "traceback", "".join(traceback.format_exception_only(e)).strip()
            self.results.append((case, kind, detail))

    def counts(self, family: str | None = None) -> Counter:
        return Counter(k for c, k, _ in self.results if family in (None, c.family))

    def bad(self) -> list[str]:
        return [f"{c.family}/{c.name}: {k}: {d}" for c, k, d in self.results if k in BAD]

    def table(self) -> str:
        families = sorted({c.family for c, _, _ in self.results})
        head = f"{'family':14s} {'tried':>6s} " + " ".join(f"{k:>10s}" for k in KINDS)
        rows = [head]
        for fam in [*families, None]:
            c = self.counts(fam)
            rows.append(
                f"{fam or 'all':14s} {sum(c.values()):6d} " + " ".join(f"{c[k]:10d}" for k in KINDS)
            )
        return "\n".join(rows)


def clean_or_traceback(e: BaseException) -> tuple[str, str]:
    """An expected exception is clean only if its message is one informative line."""
    msg = str(e).strip()
    if not msg or "validation error for" in msg or "Traceback" in msg:
        return "traceback", f"{type(e).__name__}: unhelpful message {msg[:120]!r}"
    return "clean", f"{type(e).__name__}: {msg.splitlines()[0][:160]}"


def cli_outcome(result, *, want_ok: bool = False) -> tuple[str, str]:
    """A typer CliRunner result: exit 2 with one `error:` line is clean; a traceback is not."""
    out = result.output or ""
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        text = "".join(traceback.format_exception_only(result.exception)).strip()
        return "traceback", text[:200]
    if "Traceback" in out:
        return "traceback", out.strip().splitlines()[-1][:200]
    if result.exit_code == 0:
        return (
            ("ok", "exit 0")
            if want_ok
            else ("data loss", f"bad input accepted: {out.strip()[:160]}")
        )
    errors = [line for line in out.splitlines() if line.startswith("error:")]
    if result.exit_code == 2 and (len(errors) == 1 or "Usage:" in out):
        return "clean", errors[0][:160] if errors else "usage error"
    return "traceback", f"exit {result.exit_code}: {out.strip()[-200:]}"


def store_problems(store, before: dict[str, str] | None = None) -> list[str]:
    """Versions whose files no longer hash to their catalog entry, or that vanished since
    `before`."""
    from insight.storage.hashing import tree_sha256

    problems, now = [], {}
    for rec in store.list():
        path = store.path(rec.ref)
        now[str(rec.ref)] = rec.content_hash
        if not path.is_dir():
            problems.append(f"{rec.ref}: directory missing")
        elif tree_sha256(path) != rec.content_hash:
            problems.append(f"{rec.ref}: content hash changed")
    problems += [
        f"{ref}: vanished or re-written"
        for ref, digest in (before or {}).items()
        if now.get(ref) != digest
    ]
    return problems


def snapshot(store) -> dict[str, str]:
    return {str(r.ref): r.content_hash for r in store.list()}


def print_counts(tally: Tally, title: str, started: float) -> None:
    print(f"\n{title} ({time.monotonic() - started:.0f} s)\n{tally.table()}", file=sys.stderr)
    for line in tally.bad():
        print("  BAD", line, file=sys.stderr)


def mkdir(p: Path) -> Path:
    p.mkdir(parents=True, exist_ok=True)
    return p
