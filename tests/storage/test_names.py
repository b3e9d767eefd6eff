"""Issue 20, finding 9: a name is the whole string (no trailing newline slips through), and a bad
one is refused with what is wrong and what is allowed, not pydantic's header."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from insight.cli.main import app
from insight.schemas import DatasetRef
from insight.storage import Store, StoreError

ALLOWED = (
    "expected lowercase letters, digits, '_' or '-' (1-64 chars, starting with a letter or digit)"
)


@pytest.mark.parametrize(
    "name", ["demos\n", "demos\n\n", "\ndemos", "de\nmos", "a" * 65, "-x", "", "UP", "a b"]
)
def test_bad_names_are_refused_everywhere(tmp_store: Store, name: str):
    with pytest.raises(ValueError, match="malformed dataset name"):
        DatasetRef(name=name)
    with pytest.raises(StoreError, match="malformed dataset name") as e:
        with tmp_store.publish(name, stage="ingest"):
            pass
    assert ALLOWED in str(e.value) and "validation error" not in str(e.value)
    assert tmp_store.list() == []


def test_cli_name_errors_say_what_is_allowed(tmp_store, tmp_path):
    r = CliRunner().invoke(app, ["ingest", str(tmp_path), "-d", "Bad\n", "--no-prefect"])
    assert r.exit_code == 2 and r.output.startswith("error: malformed dataset name 'Bad\\n'"), (
        r.output
    )
    r = CliRunner().invoke(app, ["store", "show", "Bad@v1"])
    assert r.exit_code == 2 and "validation error" not in r.output and ALLOWED in r.output
