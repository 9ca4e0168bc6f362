# Installed by `make venv` (pre-commit install). Every hook runs a tool of the project's .venv
# (repo: local, language: system), so pre-commit downloads nothing.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: .venv/bin/ruff check --fix --force-exclude
        language: system
        types_or: [python, jupyter]
      - id: ruff-format
        name: ruff format
        entry: .venv/bin/ruff format --force-exclude
        language: system
        types: [python]
      - id: nbstripout
        name: nbstripout (notebooks are committed without outputs)
        entry: .venv/bin/nbstripout --keep-id
        language: system
        files: ^notebooks/.*\.ipynb$
