"""Prefect task shells around the plain-function stages, with shared options."""
