# The checks CI runs before the tests (`./dev lint`), on each commit: `pip install pre-commit` once,
# then `pre-commit install`. Local hooks use the project's pinned tools in .venv (no download).
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: .venv/bin/ruff check --fix
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format
        entry: .venv/bin/ruff format
        language: system
        types: [python]
      - id: mypy
        name: mypy (the package)
        entry: .venv/bin/mypy
        language: system
        types: [python]
        pass_filenames: false
