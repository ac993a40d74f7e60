# The WebAssembly module: embind bindings over the core Scene and the motion-capture pipeline
# (bindings_simulation.cpp, bindings_mocap.cpp; value conversion shared in convert.cpp;
# API in anthrodyn.d.ts). Built only under Emscripten (the top level adds this directory then).
#
# The core is compiled here a second time, as its own library, because the bindings need
# C++ exceptions to be catchable (-fwasm-exceptions: zero-cost Wasm exception handling,
# supported by Node >= 17 and every current browser), and every object that throws or
# catches must use the same exception model. Core sources that need libraries missing
# under Emscripten (tinyxml2: the URDF reader) are left out.
#
# ANTHRODYN_WASM_SIMD (default ON since issue 17's measurement): compile the module and its
# core with -msimd128 (128-bit WebAssembly SIMD: Chrome/Edge >= 91, Firefox >= 89, Safari >=
# 16.4, Node >= 16), which turns on the f64x2 kernels of core/algorithms/aba_kernels_simd128.hpp
# and (-msse2, below) Eigen's own packets.
# The cases that run them took 0.82-0.86 of the scalar build's time, the others 0.96-1.03,
# before Eigen's packets (docs/benchmarks.md "WASM against native"). A browser without SIMD cannot compile the
# module: web/bridge.js checks first and says so. OFF builds the scalar module.

file(GLOB_RECURSE _core_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/core/*.cpp)
set(ANTHRODYN_WASM_CORE_SOURCES "")
foreach(_src IN LISTS _core_sources)
  file(READ ${_src} _text)
  string(FIND "${_text}" "tinyxml2" _needs_xml)
  if(_needs_xml EQUAL -1)
    list(APPEND ANTHRODYN_WASM_CORE_SOURCES ${_src})
  else()
    message(STATUS "anthrodyn wasm: leaving out ${_src} (needs tinyxml2)")
  endif()
endforeach()

option(ANTHRODYN_WASM_SIMD "Compile the WebAssembly module and its core with -msimd128" ON)
set(ANTHRODYN_WASM_BASE_FLAGS -fwasm-exceptions)  # without SIMD: the scalar comparison build below
# ANTHRODYN_WASM_LTO (default ON): link-time optimisation of the core with whatever links it
# (-flto at compile and link: the module is optimised as one program, so the simulator's step
# inlines across the core's files as the native build's does within them). One-human Euler
# step in the module: about 2 % faster (docs/benchmarks.md "Ninth round").
option(ANTHRODYN_WASM_LTO "Link-time optimisation of the WebAssembly module and its core" ON)
if(ANTHRODYN_WASM_LTO)
  list(APPEND ANTHRODYN_WASM_BASE_FLAGS -flto)
endif()
set(ANTHRODYN_WASM_FLAGS ${ANTHRODYN_WASM_BASE_FLAGS})
set(_wasm_simd_flags "")
if(ANTHRODYN_WASM_SIMD)
  # Eigen's own SIMD in WebAssembly: Eigen 3.4 has no WebAssembly packets, but it has SSE2
  # ones (Packet2d), and Emscripten compiles SSE2 intrinsics to 128-bit WebAssembly SIMD
  # (emmintrin.h of its sysroot; most map 1:1). With -msse2 Eigen's fixed-size products, sums
  # and dot products run two doubles at a time (docs/benchmarks.md "Eigen's SSE2 packets in
  # WebAssembly"). What Eigen 3.4 expects of an x86 compiler, given here:
  #  * compat/: an empty <mmintrin.h> (Eigen includes it; Emscripten has none and clang's own
  #    refuses off x86) and <emmintrin.h> with _mm_set1_pd kept out of a load-folding bug of
  #    LLVM 14's WebAssembly back end (the header says what it is);
  #  * -fgnuc-version=6.3: clang reports GCC 4.2, and for GCC < 6.3 Eigen computes pmin/pmax
  #    of packets with x86 inline assembly; from 6.3 on with the _mm_min_pd intrinsic;
  #  * __asm__(...) empty: from GCC 6 on Eigen's matrix-product kernel (GEBP) adds empty
  #    register-allocation hints, __asm__("" : "+x,m"(A0)), which have no meaning off x86 and
  #    no effect on the result. Nothing else this build compiles uses __asm__ (Emscripten's
  #    headers only in __REDIR, for 64-bit time_t, which they do not enable).
  set(_wasm_simd_flags -msimd128 -msse2 -I${CMAKE_CURRENT_SOURCE_DIR}/compat -fgnuc-version=6.3 "-D__asm__(...)=")
  list(APPEND ANTHRODYN_WASM_FLAGS ${_wasm_simd_flags})
endif()

# Header-only dependencies by include path, not by their imported targets: Debian's
# nlohmann_json target exports -isystem /usr/include, which would put the host's glibc
# headers in front of Emscripten's sysroot. Its headers are reached through a private
# directory holding only a link to them.
get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
get_target_property(_json_inc nlohmann_json::nlohmann_json INTERFACE_INCLUDE_DIRECTORIES)
set(_json_shim ${CMAKE_CURRENT_BINARY_DIR}/json-include)
file(MAKE_DIRECTORY ${_json_shim})
foreach(_dir IN LISTS _json_inc)
  if(EXISTS ${_dir}/nlohmann/json.hpp AND NOT EXISTS ${_json_shim}/nlohmann)
    file(CREATE_LINK ${_dir}/nlohmann ${_json_shim}/nlohmann SYMBOLIC)
  endif()
endforeach()

# The core as a library of its own for one set of compile flags (PUBLIC: what links it
# compiles with them too). Extra arguments: add_library options (EXCLUDE_FROM_ALL).
function(anthrodyn_wasm_core name flags)
  add_library(${name} STATIC ${ARGN} ${ANTHRODYN_WASM_CORE_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_include_directories(${name} SYSTEM PUBLIC ${_eigen_inc} ${_json_shim})
  target_compile_options(${name} PUBLIC ${flags})
  if(ANTHRODYN_PCH)
    target_precompile_headers(${name} PRIVATE ${ANTHRODYN_CORE_PCH_HEADERS})
  endif()
endfunction()

# The module (ES module factory createAnthrodyn) over a core library: file `output`.mjs/.wasm,
# linked with `flags` and the extra link options after them.
function(anthrodyn_wasm_module name core output flags)
  add_executable(${name} bindings_simulation.cpp bindings_mocap.cpp convert.cpp)
  target_link_libraries(${name} PRIVATE ${core})
  target_compile_options(${name} PRIVATE ${ANTHRODYN_WARNINGS})
  set_target_properties(${name} PROPERTIES OUTPUT_NAME ${output} SUFFIX ".mjs")
  target_link_options(${name} PRIVATE --bind ${flags} -O3 -sMODULARIZE=1 -sEXPORT_ES6=1
    -sEXPORT_NAME=createAnthrodyn -sALLOW_MEMORY_GROWTH=1 -sINITIAL_MEMORY=33554432 -sFILESYSTEM=0 ${ARGN})
endfunction()

# The default module: no pthreads (the page needs no COOP/COEP headers). ENVIRONMENT=web:
# Emscripten 3.1.6's Node code path uses __dirname, which ES modules lack, so Node callers
# pass `wasmBinary` (read with fs) to the factory instead (see tests/web/node/).
anthrodyn_wasm_core(anthrodyn_core_wasm "${ANTHRODYN_WASM_FLAGS}")
# LLVM 14's SLP vectorizer builds splats of just-loaded values from plain scalar code too, and
# in reduce.cpp under -msse2 one of them comes out after a store to its address (a welded
# body's Xtree = Xtree * Xr read its own new z; the Node test of a lock found it). That file
# runs once per lock change, so it goes without the SLP vectorizer; everywhere else it stays
# (without it the stand of 100 humans steps 4-5 % slower in the browser). docs/benchmarks.md
# "Eigen's SSE2 packets in WebAssembly".
if(ANTHRODYN_WASM_SIMD)
  # (-fno-lto: under link-time optimisation the vectorizers run at link time, on the whole
  # program, where a file's own flag no longer reaches; this file stays an ordinary object.)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/core/multibody/reduce.cpp
                              PROPERTIES COMPILE_OPTIONS "-fno-slp-vectorize;-fno-lto")
endif()
anthrodyn_wasm_module(anthrodyn_wasm anthrodyn_core_wasm anthrodyn "${ANTHRODYN_WASM_FLAGS}" -sENVIRONMENT=web)

# anthrodyn_wasm_mt (anthrodyn-mt.mjs, .wasm, .worker.js): the same module with threads, for
# pages served with COOP/COEP (crossOriginIsolated: SharedArrayBuffer). Its own core library
# compiled with -pthread (shared memory needs every object built with atomics). A step splits
# the humans over Simulation.setThreads(n) threads (core/parallel/workers.hpp); the
# threads are Web Workers preloaded when the module starts: the factory's `threadPool` option
# says how many (web/physics.worker.js passes 2 (n - 1): a scene rebuild briefly holds two
# simulations' threads). The default module above stays without threads.
set(ANTHRODYN_WASM_MT_FLAGS ${ANTHRODYN_WASM_FLAGS} -pthread)
anthrodyn_wasm_core(anthrodyn_core_wasm_mt "${ANTHRODYN_WASM_MT_FLAGS}" EXCLUDE_FROM_ALL)
anthrodyn_wasm_module(anthrodyn_wasm_mt anthrodyn_core_wasm_mt anthrodyn-mt "${ANTHRODYN_WASM_MT_FLAGS}"
  -sENVIRONMENT=web,worker -sPTHREAD_POOL_SIZE=Module.threadPool -sMAXIMUM_MEMORY=2147483648)
set_target_properties(anthrodyn_wasm_mt PROPERTIES EXCLUDE_FROM_ALL ON)

# The portable benchmark harness (issue 7; native-bench/portable/bench.cpp, run by
# scripts/bench.sh): the same core library and flags as the module above (-O3,
# -fwasm-exceptions, no pthreads), as a plain Node program (ENVIRONMENT=node, not
# MODULARIZE): `node anthrodyn_portable_bench.js [--quick]`. Not part of `all`.
# anthrodyn_portable_bench_scalar: the same with the core recompiled without -msimd128 and
# -msse2 (no f64x2 kernels, no Eigen packets, no auto-vectorisation), to see what 128-bit SIMD
# buys the module.
# The repository's package.json says "type": "module"; this CommonJS program needs the
# build directory to say otherwise (anthrodyn.mjs is an ES module by its suffix either way).
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/package.json "{ \"type\": \"commonjs\" }\n")
set(_bench_link_flags ${ANTHRODYN_WASM_FLAGS} -O3 -sENVIRONMENT=node -sALLOW_MEMORY_GROWTH=1
    -sINITIAL_MEMORY=33554432 -sMAXIMUM_MEMORY=2147483648 -sEXIT_RUNTIME=1
    # The .wasm embedded in the .js: Node >= 18 has fetch(), which Emscripten 3.1.6 then
    # tries on the .wasm file path and fails; an embedded binary is never fetched.
    -sSINGLE_FILE=1)
add_executable(anthrodyn_portable_bench EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/native-bench/portable/bench.cpp)
target_link_libraries(anthrodyn_portable_bench PRIVATE anthrodyn_core_wasm)
target_compile_options(anthrodyn_portable_bench PRIVATE ${ANTHRODYN_WARNINGS})
set_target_properties(anthrodyn_portable_bench PROPERTIES SUFFIX ".js")
target_link_options(anthrodyn_portable_bench PRIVATE ${_bench_link_flags})

set(_bench_scalar_link_flags ${_bench_link_flags})
if(_wasm_simd_flags)
  list(REMOVE_ITEM _bench_scalar_link_flags ${_wasm_simd_flags})
endif()
anthrodyn_wasm_core(anthrodyn_core_wasm_scalar "${ANTHRODYN_WASM_BASE_FLAGS}" EXCLUDE_FROM_ALL)
add_executable(anthrodyn_portable_bench_scalar EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/native-bench/portable/bench.cpp)
target_link_libraries(anthrodyn_portable_bench_scalar PRIVATE anthrodyn_core_wasm_scalar)
target_compile_options(anthrodyn_portable_bench_scalar PRIVATE ${ANTHRODYN_WARNINGS})
set_target_properties(anthrodyn_portable_bench_scalar PROPERTIES SUFFIX ".js")
target_link_options(anthrodyn_portable_bench_scalar PRIVATE ${_bench_scalar_link_flags})

# The -msimd128 kernels of core/algorithms/aba_kernels_simd128.hpp against the scalar
# reference (kernels::scalar), and Eigen's products on its SSE2 packets against plain loops,
# in WebAssembly (issue 17; tests/web/kernels_check.cpp):
# header-only, a plain Node program like the harness above, run by `scripts/web.sh test`.
# Not part of `all`.
add_executable(anthrodyn_kernels_check EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/tests/web/kernels_check.cpp)
target_include_directories(anthrodyn_kernels_check PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(anthrodyn_kernels_check SYSTEM PRIVATE ${_eigen_inc})
target_compile_options(anthrodyn_kernels_check PRIVATE ${ANTHRODYN_WARNINGS} ${ANTHRODYN_WASM_FLAGS} -msimd128)
set_target_properties(anthrodyn_kernels_check PROPERTIES SUFFIX ".js")
target_link_options(anthrodyn_kernels_check PRIVATE ${_bench_link_flags} -msimd128)
