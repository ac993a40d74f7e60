// Short double-array kernels of the step: copies, y + a x, and the finite check of the state
// vectors (nq, nv: ~40 entries a human), each done a few times a step.
//
// Natively these are plain loops (the compiler vectorises them) or Eigen's expressions. In
// WebAssembly the same C++ costs two to three times as much as natively (docs/benchmarks.md,
// "Eighth round" and "Ninth round"): std::copy is a call to memmove and then to libc's general
// memcpy (~20 ns for 40 doubles); the loop of y + a x is not vectorised (LLVM's run-time
// alias check for the in-place case is not emitted); Eigen's dynamic-size expressions go
// through SSE2 emulation (~10 ns for a sum over 40). With -msimd128 each is one loop of
// 128-bit loads, arithmetic and stores here, element for element the same operations, so the
// results are bit for bit those of the plain loops (tests/web/kernels_check.cpp checks it).
// no_builtin keeps the compiler from turning the copy loop back into a memcpy call.
#pragma once

#include <algorithm>
#include <cmath>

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

/// out[k] = x[k] + y[k] a (out may be x or y: each pair is loaded before it is stored).
inline void addScaledDoubles(const double* x, const double* y, double a, int n, double* out) {
  const v128_t av = wasm_f64x2_splat(a);
  int k = 0;
  for (; k + 2 <= n; k += 2)
    wasm_v128_store(out + k, wasm_f64x2_add(wasm_v128_load(x + k), wasm_f64x2_mul(wasm_v128_load(y + k), av)));
  if (k < n) out[k] = x[k] + y[k] * a;
}

/// Is every x[k] finite? (|x| <= DBL_MAX is false for an infinity and for NaN.)
inline bool allFiniteDoubles(const double* x, int n) {
  const v128_t big = wasm_f64x2_splat(1.7976931348623157e308);
  v128_t ok = wasm_i64x2_splat(-1);
  int k = 0;
  for (; k + 2 <= n; k += 2) ok = wasm_v128_and(ok, wasm_f64x2_le(wasm_f64x2_abs(wasm_v128_load(x + k)), big));
  return wasm_i64x2_all_true(ok) && (k == n || std::isfinite(x[k]));
}

#else

inline void copyDoubles(const double* src, int n, double* dst) { std::copy(src, src + n, dst); }

/// out[k] = x[k] + y[k] a (out may be x or y).
inline void addScaledDoubles(const double* x, const double* y, double a, int n, double* out) {
  for (int k = 0; k < n; ++k) out[k] = x[k] + y[k] * a;
}

/// Is every x[k] finite? x * 0 is (+-)0 for a finite x and NaN otherwise: one branch-free
/// pass, summed in independent lanes (a plain sum would be one chain of dependent adds).
inline bool allFiniteDoubles(const double* x, int n) {
  double s[4] = {0.0, 0.0, 0.0, 0.0};
  int k = 0;
  for (; k + 4 <= n; k += 4)
    for (int l = 0; l < 4; ++l) s[l] += x[k + l] * 0.0;
  for (; k < n; ++k) s[0] += x[k] * 0.0;
  return (s[0] + s[1]) + (s[2] + s[3]) == 0.0;
}

#endif

}  // namespace anthrodyn
