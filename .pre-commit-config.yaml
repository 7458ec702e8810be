# The checks CI runs (.ci/run), before each commit. Every hook runs the tools of the
# development environment (pip install -e ".[dev]"), so nothing is fetched from the network.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format --check
        entry: ruff format --check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: mypy
        name: mypy redik
        entry: mypy redik
        language: system
        pass_filenames: false
        types: [python]
      - id: nbstripout
        # A notebook's outputs (one executed viewer cell is 19 MB of inline HTML) are never committed.
        name: nbstripout
        entry: nbstripout
        language: system
        types: [jupyter]
