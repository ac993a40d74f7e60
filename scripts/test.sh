#!/usr/bin/env bash
# Every test of anthrodyn, from a fresh Debian 12 machine: installs dependencies, builds the
# native tree (Release), runs the CTest suite, builds the WebAssembly module and runs the
# Node and browser tests; and the suite under ASan + UBSan plus a fuzz smoke of every
# parser (clang build in build-asan/; ANTHRODYN_TEST_SANITIZE=0 skips them locally).
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=$(nproc)
stage() { printf '\n==== %s (%s)\n' "$1" "$(date -u +%H:%M:%S)"; }

stage "setup"
scripts/setup.sh

stage "native build (Release)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$JOBS"

stage "native tests"
ctest --test-dir build --output-on-failure -j"$JOBS"

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer, then a smoke run of
# every libFuzzer target, from ONE clang build (build-asan/): everything is compiled with
# -fsanitize=fuzzer-no-link,address,undefined (-DANTHRODYN_FUZZ=ON), which the ordinary
# test executables link and run with too. Release flags without -g (the top-level
# CMakeLists.txt sets them: -O3 -DNDEBUG; an -O1 override would save only ~23% of the
# compile time of a TU, measured on core/sim/simulator.cpp, and slow the suite down). Any
# ASan, LSan or UBSan report aborts the test or target and fails this command.
# ANTHRODYN_TEST_SANITIZE=0 skips both stages (local use only; CI runs them).
if [ "${ANTHRODYN_TEST_SANITIZE:-1}" = 1 ]; then
  stage "sanitizer build (clang, ASan + UBSan + fuzzer coverage)"
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ \
    -DANTHRODYN_FUZZ=ON -DANTHRODYN_BUILD_BENCH=OFF >/dev/null
  cmake --build build-asan -j"$JOBS"

  stage "native tests under sanitizers"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j"$JOBS"

  stage "fuzz smoke (each target 15 s or 10^5 runs, two at a time)"
  FUZZ_BUILD=build-asan FUZZ_PARALLEL="$JOBS" JOBS="$JOBS" scripts/fuzz.sh smoke
fi

if [ -x scripts/web.sh ]; then
  stage "WebAssembly build and web tests"
  # The web tests' native reference reuses build/ (no second native compile of the core).
  WEB_NATIVE_BUILD=build JOBS="$JOBS" scripts/web.sh test
fi

# Smoke run of every benchmark case (native Google Benchmark + portable harness natively and
# as WebAssembly under Node): catches a case that throws or a harness that no longer builds.
# Reuses build/ and build-wasm/, so only the two harness programs are compiled here. No
# timing is asserted (speed targets live in native-bench/, docs/benchmarks.md).
stage "benchmark smoke (scripts/bench.sh --quick)"
BENCH_NATIVE_BUILD=build BENCH_WASM_BUILD=build-wasm BENCH_SCALAR=0 JOBS="$JOBS" \
  scripts/bench.sh --quick --out build/bench-quick

stage "all test stages passed"
