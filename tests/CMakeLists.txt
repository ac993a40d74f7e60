find_package(GTest REQUIRED)
include(GoogleTest)
# One test file per source file (tests/test_*.cpp).
file(GLOB ANTHRODYN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# Test code -- the test files and util.cpp, not the engine they test -- is compiled at -O1: the
# engine, the CLI and the fuzz targets keep -O3 (README.md "Building by hand"). At -O0 the test
# executable's own, unoptimised copies of Eigen templates (the linker keeps the first copy it
# sees) slowed the engine's calls to them: Maximal.DriftStaysBelowMicrometreOverTenSeconds took
# 64 s instead of 2-4 s. GCC and clang in ISO C++ mode do not contract a*b+c at any level, so -O1 test
# code computes the same bits as -O3. Sanitizer builds instrument the test code as well.
set(ANTHRODYN_TEST_CODE_OPTIONS -O1)
# The shared helpers, and the host of the tests' precompiled header.
add_library(anthrodyn_test_util STATIC ${CMAKE_CURRENT_SOURCE_DIR}/util.cpp)
target_link_libraries(anthrodyn_test_util PUBLIC anthrodyn_core)
target_include_directories(anthrodyn_test_util PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(anthrodyn_test_util PRIVATE ${ANTHRODYN_WARNINGS} ${ANTHRODYN_TEST_CODE_OPTIONS})
# The same definitions as every test executable: they reuse this target's precompiled header
# (GoogleTest + tests/util.hpp, which includes the umbrella header), and a precompiled header
# is only valid for the flags it was made with.
target_compile_definitions(anthrodyn_test_util PRIVATE
  ANTHRODYN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ANTHRODYN_CLI="$<TARGET_FILE:anthrodyn>")
target_link_libraries(anthrodyn_test_util PRIVATE GTest::gtest)
if(ANTHRODYN_PCH)
  target_precompile_headers(anthrodyn_test_util PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/pch.hpp)
endif()
# ONE test executable, tests/anthrodyn_tests, for every tests/test_*.cpp, built in unity batches of
# six files (ANTHRODYN_UNITY_TESTS, default ON; README.md "Building by hand"): the test files
# instantiate the same Eigen and GoogleTest templates over and over, and a batch compiles them
# once -- six test files alone 90 s CPU, as one batch 31 s -- and one link replaces 47.
# Run a file's tests with e.g. `anthrodyn_tests --gtest_filter='Urdf.*'` or `ctest -R Urdf`.
option(ANTHRODYN_UNITY_TESTS "Compile the test files in unity batches (one test executable either way)" ON)
add_executable(anthrodyn_tests ${ANTHRODYN_TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/alloc_counter.cpp)
# The replaced operator new / malloc stay in a file of their own, outside the batches.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/alloc_counter.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
set_target_properties(anthrodyn_tests PROPERTIES UNITY_BUILD ${ANTHRODYN_UNITY_TESTS} UNITY_BUILD_BATCH_SIZE 6)
target_link_libraries(anthrodyn_tests PRIVATE anthrodyn_test_util anthrodyn_core GTest::gtest GTest::gtest_main)
target_include_directories(anthrodyn_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(anthrodyn_tests PRIVATE ${ANTHRODYN_WARNINGS} ${ANTHRODYN_TEST_CODE_OPTIONS})
target_compile_definitions(anthrodyn_tests PRIVATE
  ANTHRODYN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ANTHRODYN_CLI="$<TARGET_FILE:anthrodyn>")
add_dependencies(anthrodyn_tests anthrodyn)  # CLI tests run the built binary
if(ANTHRODYN_PCH)
  target_precompile_headers(anthrodyn_tests REUSE_FROM anthrodyn_test_util)
endif()
gtest_discover_tests(anthrodyn_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

if(ANTHRODYN_FUZZ)
  add_subdirectory(fuzz)
endif()
