#!/usr/bin/env bash
# Lint and format checks (part of scripts/test.sh and of the pre-commit hooks):
# ruff (lint + format) on the Python, clang-format on the C++ of cpp/ and bindings/.
# `bash scripts/lint.sh --fix` applies the fixes and the formatting instead of checking.
set -euo pipefail
cd "$(dirname "$0")/.."
RUFF=${RUFF:-ruff}
mapfile -t cxx < <(git ls-files 'cpp/*.cpp' 'cpp/*.hpp' 'bindings/*.cpp' 'bindings/*.hpp')
if [ "${1:-}" = "--fix" ]; then
  "$RUFF" check --fix .
  "$RUFF" format .
  clang-format -i "${cxx[@]}"
  exit 0
fi
echo "[lint] ruff check"
"$RUFF" check .
echo "[lint] ruff format --check"
"$RUFF" format --check .
echo "[lint] clang-format (${#cxx[@]} files)"
clang-format --dry-run -Werror "${cxx[@]}"
