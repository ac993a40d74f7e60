# Every .cpp under core/ is part of the engine library: one algorithm per file, one folder per
# concern (spatial, multibody, algorithms, lagrange, control, sim, human, io, mocap).
file(GLOB_RECURSE ANTHRODYN_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(anthrodyn_core STATIC ${ANTHRODYN_CORE_SOURCES})
target_include_directories(anthrodyn_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(anthrodyn_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
if(NOT EMSCRIPTEN)  # core/parallel/workers.hpp (a WebAssembly build has threads only with -pthread)
  find_package(Threads REQUIRED)
  target_link_libraries(anthrodyn_core PUBLIC Threads::Threads)
endif()
target_compile_options(anthrodyn_core PRIVATE ${ANTHRODYN_WARNINGS})
# The headers nearly every core file includes (ANTHRODYN_PCH, top-level CMakeLists.txt).
set(ANTHRODYN_CORE_PCH_HEADERS
  <string> <vector> <stdexcept> <Eigen/Core> <Eigen/Geometry>
  ${CMAKE_CURRENT_SOURCE_DIR}/spatial/spatial.hpp
  ${CMAKE_CURRENT_SOURCE_DIR}/multibody/joint.hpp
  ${CMAKE_CURRENT_SOURCE_DIR}/multibody/model.hpp
  ${CMAKE_CURRENT_SOURCE_DIR}/multibody/data.hpp)
set(ANTHRODYN_CORE_PCH_HEADERS "${ANTHRODYN_CORE_PCH_HEADERS}" PARENT_SCOPE)  # wasm/ uses them too
if(ANTHRODYN_PCH)
  target_precompile_headers(anthrodyn_core PRIVATE ${ANTHRODYN_CORE_PCH_HEADERS})
endif()
if(ANTHRODYN_NATIVE_ARCH)
  # x86-64-v3 = AVX2 + FMA: fast, and avoids GCC 12 false -Wmaybe-uninitialized warnings
  # that Eigen triggers in AVX-512 code paths.
  target_compile_options(anthrodyn_core PUBLIC -march=x86-64-v3)
endif()
find_path(TINYXML2_INCLUDE_DIR tinyxml2.h)
find_library(TINYXML2_LIBRARY tinyxml2)
if(TINYXML2_INCLUDE_DIR AND TINYXML2_LIBRARY AND NOT EMSCRIPTEN)
  target_include_directories(anthrodyn_core PRIVATE ${TINYXML2_INCLUDE_DIR})
  target_link_libraries(anthrodyn_core PUBLIC ${TINYXML2_LIBRARY})
endif()
