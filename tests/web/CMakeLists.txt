# The native side of the WebAssembly-vs-native comparison (tests/web/node/dynamics.test.mjs):
# tests/web/native_reference.cpp against this tree's core, compiled with the core's flags (an
# object built without the core's -march would disagree with it on Eigen's alignment). Built
# on demand by scripts/web.sh test, not by default.
add_executable(native_reference EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/native_reference.cpp)
target_link_libraries(native_reference PRIVATE anthrodyn_core)
target_include_directories(native_reference PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(native_reference PRIVATE ${ANTHRODYN_WARNINGS})
set_target_properties(native_reference PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
