#!/usr/bin/env bash
# The browser simulator: build the WebAssembly module and the three.js app, serve it, test it.
#
#   scripts/web.sh            build the wasm module (build-wasm/) and bundle the app (dist/)
#   scripts/web.sh wasm       only the wasm module, copied to web/wasm/ for the app
#   scripts/web.sh serve      build, then serve dist/ on localhost and print the URL
#   scripts/web.sh serve --threads   the same with COOP/COEP headers: the threaded module
#   scripts/web.sh dev        build the wasm, then the vite dev server (live reload) on web/
#   scripts/web.sh test       build, build the native reference, check the wasm SIMD kernels,
#                             run the Node and browser tests
#
# Needs: emscripten, node/npm, chromium (Debian packages; scripts/setup.sh installs them).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
JOBS=${JOBS:-2}
export NODE_PATH=${NODE_PATH:-/usr/share/nodejs}   # Debian's emscripten needs its node modules
stage() { printf '\n---- web: %s (%s)\n' "$1" "$(date -u +%H:%M:%S)"; }

ensure_npm() {
  if [ ! -d node_modules ] || [ package-lock.json -nt node_modules ]; then
    stage "npm ci"
    npm ci --no-audit --no-fund --loglevel=error
    touch node_modules
  fi
}

build_wasm() {
  stage "wasm module (emscripten)"
  if [ ! -f build-wasm/Makefile ]; then
    local json_dir
    json_dir=$(dirname "$(dpkg -L nlohmann-json3-dev | grep 'nlohmann_jsonConfig.cmake$' | head -1)")
    emcmake cmake -S . -B build-wasm -DCMAKE_BUILD_TYPE=Release \
      -DEigen3_DIR=/usr/share/eigen3/cmake -Dnlohmann_json_DIR="$json_dir" >/dev/null
  fi
  cmake --build build-wasm --target anthrodyn_wasm -j"$JOBS"
  # (its own call: in a build tree configured before the target existed, the first call
  # regenerates the Makefiles and only then knows it)
  cmake --build build-wasm --target anthrodyn_wasm_mt -j"$JOBS"
  mkdir -p web/wasm web/public/wasm-mt
  cp build-wasm/wasm/anthrodyn.mjs build-wasm/wasm/anthrodyn.wasm web/wasm/
  # the threaded module (COOP/COEP pages): copied as is next to the page (vite's public dir),
  # since its pthread workers import it by its own URL
  cp build-wasm/wasm/anthrodyn-mt.mjs build-wasm/wasm/anthrodyn-mt.wasm build-wasm/wasm/anthrodyn-mt.worker.js web/public/wasm-mt/
}

bundle() {
  ensure_npm
  stage "bundle the app (vite) -> dist/"
  npx vite build web --outDir ../dist --emptyOutDir --logLevel warn
}

native_reference() {
  # The native side of tests/web/node/dynamics.test.mjs, built by CMake against the core of a
  # native tree with that tree's flags: WEB_NATIVE_BUILD names one to reuse (scripts/test.sh
  # passes build/, so CI compiles the core once natively); by default a portable one in
  # build-webnative/.
  local nb=${WEB_NATIVE_BUILD:-build-webnative}
  stage "native reference (the native core of $nb/)"
  if [ ! -f "$nb/CMakeCache.txt" ]; then
    cmake -S . -B "$nb" -DCMAKE_BUILD_TYPE=Release -DANTHRODYN_BUILD_TESTS=OFF \
      -DANTHRODYN_BUILD_BENCH=OFF -DANTHRODYN_NATIVE_ARCH=OFF >/dev/null
  fi
  cmake --build "$nb" --target native_reference -j"$JOBS"
  "$nb/native_reference" "$nb/native_reference.json"
  case "$nb" in  # (WEB_NATIVE_BUILD may be relative to the project root or absolute)
    /*) export ANTHRODYN_NATIVE_REFERENCE="$nb/native_reference.json" ;;
    *) export ANTHRODYN_NATIVE_REFERENCE="$PWD/$nb/native_reference.json" ;;
  esac
}

cmd=${1:-build}
case "$cmd" in
  wasm) build_wasm ;;
  build) build_wasm; bundle ;;
  serve)
    # serve --threads: with COOP/COEP headers, so the page runs the threaded module (docs/web.md "Threads")
    if [ "${2:-}" = "--threads" ]; then export ANTHRODYN_ISOLATED=1; fi
    build_wasm; bundle
    PORT=${PORT:-8080}
    stage "serving dist/ at http://localhost:$PORT/ (Ctrl-C to stop)"
    exec npx vite preview web --outDir ../dist --host 127.0.0.1 --port "$PORT" --strictPort
    ;;
  dev)
    build_wasm; ensure_npm
    exec npx vite web --host 127.0.0.1 --port "${PORT:-5173}"
    ;;
  test)
    build_wasm; bundle; native_reference
    stage "wasm SIMD kernels against the scalar path (tests/web/kernels_check.cpp)"
    cmake --build build-wasm --target anthrodyn_kernels_check -j"$JOBS"
    node build-wasm/wasm/anthrodyn_kernels_check.js
    stage "Node tests of the wasm module"
    node --test tests/web/node/
    stage "browser tests (Playwright + Debian Chromium, headless)"
    node --test --test-concurrency=1 tests/web/browser/
    ;;
  *) echo "usage: scripts/web.sh [build|wasm|serve|dev|test]" >&2; exit 2 ;;
esac
