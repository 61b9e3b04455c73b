#!/usr/bin/env bash
# Command 2 of README.md (and .ci/run): set up what is missing (scripts/install.sh, with the test
# extras and clang-format), then the lint and format checks, the C++ tests with ctest (a Release
# build and an AddressSanitizer + UBSan build) and the Python tests with pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
LGA_EXTRAS="[test]" LGA_DEB_EXTRA="clang-format" source scripts/install.sh

bash scripts/lint.sh

JOBS=${JOBS:-2}
echo "[test] C++ tests (Release)"
cmake -S . -B build/ctest -DCMAKE_BUILD_TYPE=Release -DLGA_BUILD_TESTS=ON -DLGA_BUILD_PYTHON=OFF >/dev/null
cmake --build build/ctest -j "$JOBS"
ctest --test-dir build/ctest --output-on-failure -j "$JOBS"

echo "[test] C++ tests (AddressSanitizer + UndefinedBehaviorSanitizer)"
cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=Debug -DLGA_SANITIZE=ON -DLGA_BUILD_TESTS=ON -DLGA_BUILD_PYTHON=OFF >/dev/null
cmake --build build/asan -j "$JOBS"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build/asan --output-on-failure -j "$JOBS"

echo "[test] Python tests"
# Run from tests/ so that the installed package, not the source tree, is imported.
cd tests && "$LGA_PYTHON" -m pytest -q -p no:cacheprovider "$@"
