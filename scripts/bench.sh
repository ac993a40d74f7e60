#!/usr/bin/env bash
# Scaling benchmarks, Fig. 1 and WASM against native (issue 7; docs/benchmarks.md).
#
#   scripts/bench.sh [--quick] [--out DIR]
#
# 1. builds the native Release benchmarks (build-bench/: anthrodyn_bench + the portable
#    harness native-bench/portable/bench.cpp against the same core library and flags) and,
#    if emscripten is installed, the portable harness as WebAssembly (build-wasm-bench/:
#    the module's build, -msimd128, and a scalar build beside it unless BENCH_SCALAR=0);
# 2. runs the Google Benchmark cases Fig1/* and Scale/* (native-bench/bench_scaling.cpp) ->
#    DIR/bench.json, and Contact/* (native-bench/bench_contact.cpp) -> DIR/contact.json; native-bench/fig1.mjs -> DIR/fig1.csv, DIR/fig1.svg, DIR/fig1_fit.json;
# 3. runs the portable harness natively and under Node -> DIR/portable_*.jsonl, and ours
#    against MuJoCo's WebAssembly build (npm @mujoco/mujoco, a dev dependency) in one Node
#    process (native-bench/portable/mujoco_wasm.mjs) -> DIR/portable_mujoco.jsonl;
# 4. writes DIR/summary.md (machine, load, fit, ratios, wasm/native and MuJoCo tables) and prints it.
#
# --quick: K <= 10, --benchmark_min_time=0.01, short portable batches: a smoke run for CI
# that finishes in well under a minute once built (the builds are not counted; the run
# time is printed). No timing is asserted anywhere: the exit status is non-zero only if a
# case fails (throws, errors) or a tool is missing.
# Default DIR = build-bench/results. JOBS (default 2) = build parallelism.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
QUICK=0
OUT=build-bench/results
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) QUICK=1 ;;
    --out) OUT=${2:?--out needs a directory}; shift ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "usage: scripts/bench.sh [--quick] [--out DIR]" >&2; exit 2 ;;
  esac
  shift
done
JOBS=${JOBS:-2}
# Build directories: BENCH_NATIVE_BUILD (default build-bench) and BENCH_WASM_BUILD (default
# build-wasm-bench). scripts/test.sh points them at its own build/ and build-wasm/ (the same
# Release / emcmake configuration), so the CI smoke run compiles only the harnesses.
NATIVE_BUILD=${BENCH_NATIVE_BUILD:-build-bench}
WASM_BUILD=${BENCH_WASM_BUILD:-build-wasm-bench}
export NODE_PATH=${NODE_PATH:-/usr/share/nodejs}   # Debian's emscripten needs its node modules
stage() { printf '\n---- bench: %s (%s)\n' "$1" "$(date -u +%H:%M:%S)"; }
LOAD_START=$(cut -d' ' -f1-3 /proc/loadavg)
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)

# ---- builds (not part of the timed run) -----------------------------------------------
stage "native build ($NATIVE_BUILD/, Release)"
if [ ! -f $NATIVE_BUILD/CMakeCache.txt ]; then
  cmake -S . -B $NATIVE_BUILD -DCMAKE_BUILD_TYPE=Release -DANTHRODYN_BUILD_TESTS=OFF >/dev/null
fi
cmake --build $NATIVE_BUILD -j"$JOBS" --target anthrodyn_core
# Flags the project gives native code (top-level CMakeLists.txt: -O3 -DNDEBUG, and
# -march=x86-64-v3 when the configure check turned it on) for the binaries compiled here directly.
NATIVE_FLAGS=(-std=c++17 -O3 -DNDEBUG)
# (ANTHRODYN_NATIVE_ARCH_ACTIVE: the outcome of the configure-time check, CMakeLists.txt)
if grep -q '^ANTHRODYN_NATIVE_ARCH_ACTIVE:INTERNAL=ON' $NATIVE_BUILD/CMakeCache.txt; then NATIVE_FLAGS+=(-march=x86-64-v3); fi
NATIVE_LIBS=()
if ls /usr/lib/*/libtinyxml2.so >/dev/null 2>&1 && grep -q '^TINYXML2_LIBRARY:FILEPATH=/' $NATIVE_BUILD/CMakeCache.txt; then
  NATIVE_LIBS+=(-ltinyxml2)
fi
# The tree's compiler (CMake prefers clang++, CMakeLists.txt) compiles the harnesses too.
NATIVE_CXX=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' $NATIVE_BUILD/CMakeCache.txt | head -1)
NATIVE_CXX=${NATIVE_CXX:-c++}
CORE_LIB=$NATIVE_BUILD/core/libanthrodyn_core.a
BENCH_BIN=$NATIVE_BUILD/native-bench/anthrodyn_bench
if ! cmake --build $NATIVE_BUILD -j"$JOBS" --target anthrodyn_bench; then
  # anthrodyn_bench also holds other benchmark files (peer engines, ...): if one of them
  # does not build, the scaling cases still run, from a binary of bench_scaling.cpp alone.
  BENCH_BIN=$NATIVE_BUILD/anthrodyn_scaling_bench
  echo "bench: target anthrodyn_bench failed to build (see above); using $BENCH_BIN (native-bench/bench_scaling.cpp alone)"
  if [ ! -x "$BENCH_BIN" ] || [ "$CORE_LIB" -nt "$BENCH_BIN" ] || [ native-bench/bench_scaling.cpp -nt "$BENCH_BIN" ] || \
     [ native-bench/portable/cases.hpp -nt "$BENCH_BIN" ]; then
    "$NATIVE_CXX" "${NATIVE_FLAGS[@]}" -I. -isystem /usr/include/eigen3 native-bench/bench_scaling.cpp "$CORE_LIB" \
      "${NATIVE_LIBS[@]}" -lbenchmark_main -lbenchmark -pthread -o "$BENCH_BIN"
  fi
fi
[ -x "$BENCH_BIN" ] || { echo "bench: $BENCH_BIN was not built (Google Benchmark missing?)" >&2; exit 1; }

# The portable harness natively: one translation unit, the same flags, the same core library.
PORTABLE_NATIVE=$NATIVE_BUILD/anthrodyn_portable_bench
if [ ! -x "$PORTABLE_NATIVE" ] || [ "$CORE_LIB" -nt "$PORTABLE_NATIVE" ] || \
   [ native-bench/portable/bench.cpp -nt "$PORTABLE_NATIVE" ] || [ native-bench/portable/cases.hpp -nt "$PORTABLE_NATIVE" ]; then
  echo "$NATIVE_CXX ${NATIVE_FLAGS[*]} native-bench/portable/bench.cpp -> $PORTABLE_NATIVE"
  "$NATIVE_CXX" "${NATIVE_FLAGS[@]}" -I. -isystem /usr/include/eigen3 native-bench/portable/bench.cpp "$CORE_LIB" "${NATIVE_LIBS[@]}" \
    -o "$PORTABLE_NATIVE"
fi

WASM=0
if command -v emcmake >/dev/null && command -v emcc >/dev/null && command -v node >/dev/null; then
  stage "wasm build ($WASM_BUILD/, emscripten, -O3)"
  if [ ! -f $WASM_BUILD/CMakeCache.txt ]; then
    json_dir=$(dirname "$(dpkg -L nlohmann-json3-dev 2>/dev/null | grep 'nlohmann_jsonConfig.cmake$' | head -1)")
    emcmake cmake -S . -B $WASM_BUILD -DCMAKE_BUILD_TYPE=Release \
      -DEigen3_DIR=/usr/share/eigen3/cmake -Dnlohmann_json_DIR="$json_dir" >/dev/null
  fi
  wasm_targets=(anthrodyn_portable_bench anthrodyn_wasm)  # anthrodyn_wasm: the module, for the MuJoCo case
  if [ "${BENCH_SCALAR:-1}" != 0 ]; then wasm_targets+=(anthrodyn_portable_bench_scalar); fi
  cmake --build $WASM_BUILD -j"$JOBS" --target "${wasm_targets[@]}"
  WASM=1
else
  echo "bench: emscripten (emcmake/emcc) or node not found: the WASM part is skipped"
fi

# ---- the run ------------------------------------------------------------------------------
RUN_START=$(date +%s.%N)
fail=0
if [ "$QUICK" = 1 ]; then
  GB_ARGS=(--benchmark_filter='^(Fig1|Scale)/[^/]+/(1|2|5|10)$' --benchmark_min_time=0.01)
  PORTABLE_ARGS=(--quick)
else
  GB_ARGS=(--benchmark_filter='^(Fig1|Scale)/' --benchmark_repetitions=3 --benchmark_report_aggregates_only=true)
  PORTABLE_ARGS=()
fi
stage "Google Benchmark: ${GB_ARGS[*]}"
"$BENCH_BIN" "${GB_ARGS[@]}" --benchmark_out="$OUT/bench.json" --benchmark_out_format=json || fail=1

# Contact (native-bench/bench_contact.cpp): the compliant stage's cost; --quick: a smoke run.
if [ "$QUICK" = 1 ]; then CONTACT_ARGS=(--benchmark_min_time=0.01); else CONTACT_ARGS=(--benchmark_repetitions=3 --benchmark_report_aggregates_only=true); fi
stage "Google Benchmark: Contact/ ${CONTACT_ARGS[*]}"
"$BENCH_BIN" --benchmark_filter='^Contact/' "${CONTACT_ARGS[@]}" --benchmark_out="$OUT/contact.json" --benchmark_out_format=json || fail=1

stage "Fig. 1 (native-bench/fig1.mjs)"
node native-bench/fig1.mjs "$OUT/bench.json" "$OUT/fig1.csv" "$OUT/fig1.svg" "$OUT/fig1_fit.json" || fail=1

stage "portable harness, native"
"$PORTABLE_NATIVE" "${PORTABLE_ARGS[@]}" | tee "$OUT/portable_native.jsonl" || fail=1
rm -f "$OUT/portable_wasm.jsonl" "$OUT/portable_wasm_scalar.jsonl" "$OUT/portable_mujoco.jsonl"
if [ "$WASM" = 1 ]; then
  stage "portable harness, WebAssembly under Node $(node --version)"
  node $WASM_BUILD/wasm/anthrodyn_portable_bench.js "${PORTABLE_ARGS[@]}" | tee "$OUT/portable_wasm.jsonl" || fail=1
  if [ -f $WASM_BUILD/wasm/anthrodyn_portable_bench_scalar.js ] && [ "${BENCH_SCALAR:-1}" != 0 ]; then
    stage "portable harness, WebAssembly without SIMD"
    node $WASM_BUILD/wasm/anthrodyn_portable_bench_scalar.js "${PORTABLE_ARGS[@]}" --label wasm_scalar \
      | tee "$OUT/portable_wasm_scalar.jsonl" || fail=1
  fi
  if [ -f node_modules/@mujoco/mujoco/mujoco.wasm ]; then
    stage "ours against MuJoCo's WebAssembly build (@mujoco/mujoco) under Node"
    node native-bench/portable/mujoco_wasm.mjs "${PORTABLE_ARGS[@]}" --wasm-dir "$WASM_BUILD/wasm" \
      | tee "$OUT/portable_mujoco.jsonl" || fail=1
  else
    echo "bench: node_modules/@mujoco/mujoco missing (npm ci): the MuJoCo comparison is skipped"
  fi
fi
RUN_S=$(awk -v a="$RUN_START" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')

stage "summary -> $OUT/summary.md"
MACHINE_CPU=$(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -1)
export BENCH_CPU="$MACHINE_CPU" BENCH_CORES="$(nproc)" BENCH_LOAD_START="$LOAD_START" \
  BENCH_LOAD_END="$(cut -d' ' -f1-3 /proc/loadavg)" BENCH_RUN_S="$RUN_S" BENCH_QUICK="$QUICK" \
  BENCH_NATIVE_FLAGS="${NATIVE_FLAGS[*]}" BENCH_CXX="$("$NATIVE_CXX" --version | head -1)" \
  BENCH_EMCC="$( [ "$WASM" = 1 ] && emcc --version 2>/dev/null | head -1 || echo none)" \
  BENCH_NODE="$(node --version)" BENCH_COMMIT="$(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(
    n=$(git status --porcelain -- core 2>/dev/null | wc -l); [ "$n" -gt 0 ] && echo " + $n uncommitted core/ change(s) in the work tree")"
node native-bench/portable/summary.mjs "$OUT" || fail=1
printf '\nbench: run took %.1f s (builds excluded); results in %s\n' "$RUN_S" "$OUT"
if [ "$fail" != 0 ]; then echo "bench: some case failed (see above)" >&2; exit 1; fi
