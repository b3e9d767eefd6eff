"""Prefect-facing helpers for the flows: task options (retries, caching), task runners, artifacts.

The only package besides `insight.flows` that imports Prefect; stages below it stay plain Python.
"""
