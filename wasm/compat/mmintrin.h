// Empty: Eigen's SSE path includes <mmintrin.h> (MMX), which Emscripten does not provide and
// clang's own refuses off x86. Nothing of MMX is used. Only on the include path of the -msse2
// (SIMD) WebAssembly build (wasm/CMakeLists.txt).
#pragma once
