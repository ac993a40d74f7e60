// Copies of short double arrays: the step's state vectors (nq, nv: ~40 entries a human), copied
// a dozen times a step. Natively std::copy (libc's vectorised memmove). In WebAssembly std::copy
// is a call to memmove and then to libc's general memcpy, ~20 ns for 40 doubles (Eigen's
// dynamic-size assignment ~45 ns): with -msimd128, 128-bit loads and stores in line instead
// (docs/benchmarks.md, "Eighth round"). no_builtin keeps the compiler from turning the loop
// back into a memcpy call.
#pragma once

#include <algorithm>

#if defined(__wasm_simd128__)
#include <wasm_simd128.h>
#endif

namespace anthrodyn {

#if defined(__wasm_simd128__)
__attribute__((no_builtin("memcpy", "memmove"))) inline void copyDoubles(const double* src, int n, double* dst) {
  int k = 0;
  for (; k + 2 <= n; k += 2) wasm_v128_store(dst + k, wasm_v128_load(src + k));
  if (k < n) dst[k] = src[k];
}
#else
inline void copyDoubles(const double* src, int n, double* dst) { std::copy(src, src + n, dst); }
#endif

}  // namespace anthrodyn
