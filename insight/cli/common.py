"""Shared CLI plumbing: store option, one-line errors with a non-zero exit."""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Annotated

import typer
from pydantic import ValidationError

from insight.config import first_error
from insight.storage import Store, StoreError, open_store

StoreOpt = Annotated[
    Path | None,
    typer.Option(
        "--store", help="Store root (default: $INSIGHT_HOME or <project>/.insight/store)."
    ),
]

#: exceptions that are the user's to fix: printed as one line, exit code 2
USER_ERRORS: tuple[type[BaseException], ...] = (ValueError, FileNotFoundError, PermissionError)


def get_store(store: Path | None) -> Store:
    return open_store(store)


def user_errors(fn):
    """Turn expected errors into `error: ...` on stderr and exit code 2 (no traceback)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except (StoreError, *USER_ERRORS) as e:
            if isinstance(e, ValidationError):  # not pydantic's "1 validation error for X" header
                msg = first_error(e, type(e).__name__)
            else:
                msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
            typer.echo(f"error: {msg}", err=True)
            raise typer.Exit(2) from None

    return wrapper
