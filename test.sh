#!/usr/bin/env bash
# Installs missing Debian packages, builds Metamorph (Release, into build/) and runs every test.
# GUI tests run under xvfb-run. Then the core and CLI tests run again under AddressSanitizer and
# UndefinedBehaviorSanitizer (build-asan/). Set METAMORPH_SKIP_ASAN=1 to skip that second stage.
set -euo pipefail
cd "$(dirname "$0")"
.ci/ensure-deps
jobs=$(nproc)
export CCACHE_DIR=${CCACHE_DIR:-$HOME/.cache/ccache}

echo "== build (Release) =="
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"

echo "== tests (Release; GUI tests under Xvfb) =="
xvfb-run -a -s "-screen 0 1600x1000x24" ctest --preset release -j "$jobs"

if [ "${METAMORPH_SKIP_ASAN:-0}" != 1 ]; then
  echo "== tests (AddressSanitizer + UBSan: core and CLI) =="
  cmake --preset asan >/dev/null
  cmake --build --preset asan -j "$jobs"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --preset asan -j "$jobs" -LE "gui|benchmark"
fi
echo "== all tests passed =="
