find_package(GTest REQUIRED)
include(GoogleTest)
# One test executable per tests/test_*.cpp (one test file per source file).
file(GLOB ANTHRODYN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The shared helpers are compiled once, not once per test executable (4 s each at -O3).
add_library(anthrodyn_test_util STATIC ${CMAKE_CURRENT_SOURCE_DIR}/util.cpp)
target_link_libraries(anthrodyn_test_util PUBLIC anthrodyn_core)
target_include_directories(anthrodyn_test_util PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(anthrodyn_test_util PRIVATE ${ANTHRODYN_WARNINGS})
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
foreach(src ${ANTHRODYN_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE anthrodyn_test_util anthrodyn_core GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${ANTHRODYN_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    ANTHRODYN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ANTHRODYN_CLI="$<TARGET_FILE:anthrodyn>")
  add_dependencies(${name} anthrodyn)  # CLI tests run the built binary
  if(ANTHRODYN_PCH)
    target_precompile_headers(${name} REUSE_FROM anthrodyn_test_util)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

if(ANTHRODYN_FUZZ)
  add_subdirectory(fuzz)
endif()
