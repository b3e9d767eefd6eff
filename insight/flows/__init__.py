"""Prefect flows: thin shells over the stage functions, one module per stage."""
