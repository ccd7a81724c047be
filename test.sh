#!/usr/bin/env bash
# Installs missing Debian packages, builds Metamorph (Release, into build/) and runs every test.
# GUI tests run under xvfb-run. Then the core and CLI tests run again under AddressSanitizer and
# UndefinedBehaviorSanitizer (build-asan/, clang). Set METAMORPH_SKIP_ASAN=1 to skip that second stage.
# Last, the libFuzzer targets of the same build run for METAMORPH_FUZZ_SECONDS each (default 45;
# 0 skips the stage) on copies of their seed corpora (docs/testing.md).
set -euo pipefail
cd "$(dirname "$0")"
.ci/ensure-deps
jobs=$(nproc)
export CCACHE_DIR=${CCACHE_DIR:-$HOME/.cache/ccache}

echo "== build (Release) =="
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
# The cow-triceratops demo's meshes are third-party files kept outside the repository (issue 22):
# copy them from ../shared/assets, checked by SHA-256, where that folder exists.
if [ -d ../shared/assets ]; then
  build/app/metamorph-cli demo-assets --from ../shared/assets --out assets >/dev/null
else
  echo "note: ../shared/assets not found, so the cow-triceratops demo's meshes (cow.obj, triceratops.obj) are not" \
       "in assets/; their public sources are in assets/README.md, and" \
       "'build/app/metamorph-cli demo-assets --from DIR --out assets' puts them in place. Tests that need them are skipped." >&2
fi

echo "== tests (Release; GUI tests under Xvfb) =="
xvfb-run -a -s "-screen 0 1600x1000x24" ctest --preset release -j "$jobs"

# build-asan/ used to be a gcc build; the compiler of a build folder cannot change.
if [ -f build-asan/CMakeCache.txt ] && ! grep -q '^CMAKE_CXX_COMPILER:.*clang' build-asan/CMakeCache.txt; then
  rm -rf build-asan
fi
if [ "${METAMORPH_SKIP_ASAN:-0}" != 1 ]; then
  echo "== tests (AddressSanitizer + UBSan: core and CLI) =="
  cmake --preset asan >/dev/null
  cmake --build --preset asan -j "$jobs"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --preset asan -j "$jobs" -LE "gui|benchmark"
fi
fuzz_seconds=${METAMORPH_FUZZ_SECONDS:-45}
if [ "$fuzz_seconds" != 0 ]; then
  echo "== fuzzing (libFuzzer + ASan + UBSan: ${fuzz_seconds} s per target, ${jobs} at a time) =="
  cmake --preset asan >/dev/null
  cmake --build --preset asan -j "$jobs" --target fuzzers
  work=$(mktemp -d)
  # One target on a scratch copy of its seed corpus; a crash, sanitizer report, timeout (10 s per
  # input) or memory blow-up (2 GiB) makes it exit non-zero and leaves the input in $work.
  fuzz_one() {
    mkdir -p "$work/$1"
    cp tests/fuzz/corpus/"$1"/* "$work/$1/"
    ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      build-asan/tests/fuzz/fuzz_"$1" "$work/$1" -max_total_time="$fuzz_seconds" -timeout=10 -rss_limit_mb=2048 \
      -max_len=16384 -print_final_stats=1 -artifact_prefix="$work/$1-" >"$work/$1.log" 2>&1
  }
  targets=(obj mesh project global commands)
  for target in "${targets[@]}"; do
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
    (
      rc=0
      fuzz_one "$target" || rc=$?
      echo "$rc" >"$work/$target.rc"
    ) &
  done
  wait
  failed=0
  for target in "${targets[@]}"; do
    if [ "$(cat "$work/$target.rc" 2>/dev/null)" = 0 ]; then
      echo "  $target: $(grep -m1 '^stat::number_of_executed_units' "$work/$target.log" | awk '{print $2}') inputs, no findings"
    else
      tail -n 40 "$work/$target.log"
      echo "fuzz target $target found a problem: see $work/$target.log and $work/$target-*;" \
           "add the input to tests/fuzz/regressions/$target/ with the fix" >&2
      failed=1
    fi
  done
  [ "$failed" = 0 ] || exit 1
  rm -rf "$work"
fi
echo "== all tests passed =="
