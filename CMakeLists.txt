cmake_minimum_required(VERSION 3.20)
# Native builds prefer clang++ where it is installed (Debian's clang 14 beside GCC 12): the
# same code runs ~20 % faster from it (ABA on the human 2.11 -> 1.72 us, docs/benchmarks.md
# "Compilers"). A compiler given by CMAKE_CXX_COMPILER, the CXX variable or a toolchain file
# (emcmake's) is kept; -DCMAKE_CXX_COMPILER=g++ builds with GCC.
if(NOT DEFINED CMAKE_CXX_COMPILER AND NOT DEFINED ENV{CXX} AND NOT DEFINED CMAKE_TOOLCHAIN_FILE)
  find_program(ANTHRODYN_CLANGXX NAMES clang++)
  if(ANTHRODYN_CLANGXX)
    set(CMAKE_CXX_COMPILER "${ANTHRODYN_CLANGXX}")
  endif()
endif()
project(anthrodyn VERSION 0.1.0 LANGUAGES CXX)

# Release with -O3 by default: dynamics code is unusable at -O0.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ANTHRODYN_NATIVE_ARCH "Compile native code for x86-64-v3 (AVX2, FMA) where the compiler targets x86-64 and this machine runs such code (checked at configure time); OFF: portable code" ON)
option(ANTHRODYN_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(ANTHRODYN_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only; see scripts/fuzz.sh)" OFF)
option(ANTHRODYN_BUILD_TESTS "Build GoogleTest tests" ON)
option(ANTHRODYN_BUILD_BENCH "Build Google Benchmark cases" ON)
# Precompiled headers: Eigen and the engine's common headers for the core, plus GoogleTest
# and tests/util.hpp (the umbrella header) for the tests, parsed once per build instead of
# once per file: parsing them is ~40 % of a test file's compile at -O3 (8 of 19 s CPU for
# tests/test_simulator.cpp with GCC 12). OFF gives the plain build (e.g. to check that every
# file includes what it uses); with ccache set CCACHE_SLOPPINESS=pch_defines,time_macros.
option(ANTHRODYN_PCH "Precompiled headers for the core and the tests" ON)

if(EMSCRIPTEN)
  set(ANTHRODYN_BUILD_TESTS OFF)
  set(ANTHRODYN_BUILD_BENCH OFF)
  set(ANTHRODYN_NATIVE_ARCH OFF)
endif()

# -march=x86-64-v3 (AVX, AVX2, FMA, BMI1/2, ...) only where it can run: the compiler must
# target x86-64 (an aarch64 compiler rejects the flag) and the machine that configures must
# execute such code (an x86-64 CPU without AVX2 dies of SIGILL). Checked by compiling and
# running a program with the flag; anything else -- another architecture, an older CPU,
# a cross build, a compiler without the flag -- builds portable code. The normal variable
# set here shadows the cache option for the rest of the configuration (core/CMakeLists.txt
# adds the flag when it is ON); ANTHRODYN_NATIVE_ARCH_ACTIVE records the outcome in the
# cache for scripts (scripts/bench.sh compiles its harness with the same flags).
if(ANTHRODYN_NATIVE_ARCH)
  if(CMAKE_CROSSCOMPILING OR NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    set(_anthrodyn_v3_runs OFF)
  else()
    include(CheckCXXSourceRuns)
    set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v3")
    # Runs AVX2 + FMA instructions; the compiler may use VEX encodings anywhere in main, so a
    # CPU without them fails the check by SIGILL as well as by the cpuid test.
    check_cxx_source_runs([=[
#if !defined(__x86_64__) || !defined(__AVX2__) || !defined(__FMA__)
#error "not compiling for x86-64-v3"
#endif
#include <immintrin.h>
int main(int argc, char**) {
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma") || !__builtin_cpu_supports("bmi2")) return 1;
  const __m256d x = _mm256_set1_pd(static_cast<double>(argc));
  const __m256d y = _mm256_fmadd_pd(x, x, x);  // 1 * 1 + 1
  return _mm256_cvtsd_f64(y) == 2.0 ? 0 : 1;
}
]=] ANTHRODYN_CPU_RUNS_X86_64_V3)
    unset(CMAKE_REQUIRED_FLAGS)
    set(_anthrodyn_v3_runs ${ANTHRODYN_CPU_RUNS_X86_64_V3})
  endif()
  if(NOT _anthrodyn_v3_runs)
    message(STATUS "anthrodyn: -march=x86-64-v3 not used (the compiler does not target x86-64, or this "
                   "machine cannot run AVX2/FMA code, or a cross build): portable code")
    set(ANTHRODYN_NATIVE_ARCH OFF)
  else()
    message(STATUS "anthrodyn: -march=x86-64-v3 (AVX2, FMA): this machine runs it")
  endif()
endif()
set(ANTHRODYN_NATIVE_ARCH_ACTIVE ${ANTHRODYN_NATIVE_ARCH} CACHE INTERNAL "-march=x86-64-v3 in use (set by the configure check)")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)

set(ANTHRODYN_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual)
# (-Wnull-dereference is left out: at -O3 GCC 12 reports it inside Eigen's comma
# initializer and nlohmann/json, never in our code.)

if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports -Warray-bounds false positives inside AVX intrinsics inlined from
  # Eigen's fixed-size Vector3 code (reads of a 32-byte register from a 24-byte object
  # that Eigen masks). Not our code's bounds; every other warning stays on.
  list(APPEND ANTHRODYN_WARNINGS -Wno-array-bounds)
endif()

if(ANTHRODYN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if(ANTHRODYN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ANTHRODYN_FUZZ=ON needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  # Everything (the core library in particular) gets sanitizer + coverage instrumentation;
  # only the fuzz targets link libFuzzer's main (tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if((ANTHRODYN_SANITIZE OR ANTHRODYN_FUZZ) AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # Round like GCC in ISO C++ mode (no a*b+c -> fma contraction): the example-file tests
  # (ModelIo/Urdf.ExampleFileIsCurrent) compare the generated model with data/ bit for bit,
  # and clang's default -ffp-contract=on changes the last bits of the segment inertias.
  add_compile_options(-ffp-contract=off)
endif()

if((ANTHRODYN_SANITIZE OR ANTHRODYN_FUZZ) AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # GCC defines __SANITIZE_ADDRESS__ under -fsanitize=address; clang 14 does not. The
  # allocation counter (tests/alloc_counter.hpp) tests it to leave malloc to ASan
  # (interposed, glibc's free of ASan memory aborts: "free(): invalid size"), and Eigen and
  # libstdc++ read it too, so it is defined for every target, as GCC does (one definition for
  # the core and the tests alike, and one for the tests' precompiled header).
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS "-fsanitize=address")
  set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=address")
  check_cxx_source_compiles("#ifndef __SANITIZE_ADDRESS__\n#error\n#endif\nint main() {}" ANTHRODYN_CXX_DEFINES_SANITIZE_ADDRESS)
  unset(CMAKE_REQUIRED_FLAGS)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  if(NOT ANTHRODYN_CXX_DEFINES_SANITIZE_ADDRESS)
    add_compile_definitions(__SANITIZE_ADDRESS__=1)
  endif()
endif()

add_subdirectory(core)

if(EMSCRIPTEN)
  add_subdirectory(wasm)
else()
  add_subdirectory(apps/cli)
  add_subdirectory(tests/web)  # native_reference (EXCLUDE_FROM_ALL) for the web tests
  if(ANTHRODYN_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
  if(ANTHRODYN_BUILD_BENCH)
    add_subdirectory(native-bench)
  endif()
endif()
