# `pre-commit install` runs these on every commit; `pre-commit run --all-files` on the whole tree.
# Local hooks use the tools of the development environment (pip install -e ".[dev]" brings ruff and
# pre-commit; clang-format is Debian's package), so nothing is fetched at commit time.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --fix
        language: system
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format
        entry: ruff format
        language: system
        types_or: [python, pyi]
      - id: clang-format
        name: clang-format
        entry: clang-format -i
        language: system
        files: ^(cpp|bindings)/.*\.(cpp|hpp)$
