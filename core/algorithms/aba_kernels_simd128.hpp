// WebAssembly SIMD (128-bit, f64x2) versions of the 6 x N kernels of aba_kernels.hpp, for
// builds with -msimd128 (issue 17): Eigen 3.4.0 has no wasm SIMD packets, so without these
// the wasm build computes every 6 x N product one double at a time. Same signatures and
// storage as the scalar versions (column-major raw arrays); aba_kernels.hpp picks these when
// __wasm_simd128__ is defined and keeps the scalar ones callable as kernels::scalar::*
// (the reference: tests/web/kernels_check.cpp checks both to 1e-13 relative).
//
// A 6-vector (a column of IA, S, U) is three f64x2 lanes, rows (0,1), (2,3), (4,5): the
// products of Table 7.1 become sums of columns scaled by splatted scalars (U_k = IA S_k =
// sum_l IA_l S_lk), two rows per instruction. shiftToParent stays scalar: a column-wise f64x2
// version (X^T Ia X = (N^T X)^T, N = Ia X, with a 2 x 2-block transpose) was tried and ran
// no faster than the nine cross products in a wasm micro-benchmark (0.8-1.0x), and lost the
// exact symmetry of IA; only its final IAp += K is f64x2 (kernels::addMat6, aba_kernels.hpp).
// Internal header: included by aba_kernels.hpp only.
#pragma once

#if !defined(__wasm_simd128__)
#error "aba_kernels_simd128.hpp needs -msimd128"
#endif

#include <wasm_simd128.h>

namespace anthrodyn::kernels::simd128 {

/// A 6-vector in three f64x2 lanes: r[b] holds rows 2b, 2b + 1.
struct Col6 {
  v128_t r[3];
};
EIGEN_ALWAYS_INLINE Col6 load6(const double* p) {
  return {{wasm_v128_load(p), wasm_v128_load(p + 2), wasm_v128_load(p + 4)}};
}
EIGEN_ALWAYS_INLINE void store6(double* p, const Col6& x) {
  for (int b = 0; b < 3; ++b) wasm_v128_store(p + 2 * b, x.r[b]);
}
/// x s
EIGEN_ALWAYS_INLINE Col6 scaled(const Col6& x, double s) {
  const v128_t k = wasm_f64x2_splat(s);
  Col6 y;
  for (int b = 0; b < 3; ++b) y.r[b] = wasm_f64x2_mul(x.r[b], k);
  return y;
}
/// acc + x s
EIGEN_ALWAYS_INLINE Col6 axpy(const Col6& acc, const Col6& x, double s) {
  const v128_t k = wasm_f64x2_splat(s);
  Col6 y;
  for (int b = 0; b < 3; ++b) y.r[b] = wasm_f64x2_add(acc.r[b], wasm_f64x2_mul(x.r[b], k));
  return y;
}
EIGEN_ALWAYS_INLINE Col6 operator+(const Col6& x, const Col6& z) {
  Col6 y;
  for (int b = 0; b < 3; ++b) y.r[b] = wasm_f64x2_add(x.r[b], z.r[b]);
  return y;
}
EIGEN_ALWAYS_INLINE Col6 operator-(const Col6& x, const Col6& z) {
  Col6 y;
  for (int b = 0; b < 3; ++b) y.r[b] = wasm_f64x2_sub(x.r[b], z.r[b]);
  return y;
}
EIGEN_ALWAYS_INLINE double sumLanes(v128_t x) { return wasm_f64x2_extract_lane(x, 0) + wasm_f64x2_extract_lane(x, 1); }
/// a^T x over rows 0..5
EIGEN_ALWAYS_INLINE double dot6(const double* a, const Col6& x) {
  v128_t p = wasm_f64x2_mul(wasm_v128_load(a), x.r[0]);
  p = wasm_f64x2_add(p, wasm_f64x2_mul(wasm_v128_load(a + 2), x.r[1]));
  p = wasm_f64x2_add(p, wasm_f64x2_mul(wasm_v128_load(a + 4), x.r[2]));
  return sumLanes(p);
}
/// a^T x over rows 0..2 (an angular S column: rows 3..5 are not read)
EIGEN_ALWAYS_INLINE double dot3(const double* a, const Col6& x) {
  return sumLanes(wasm_f64x2_mul(wasm_v128_load(a), x.r[0])) + a[2] * wasm_f64x2_extract_lane(x.r[1], 0);
}
/// U = IA S and D = S^T U (RBDA Table 7.1), as kernels::scalar::projectInertia: column k of
/// U = sum_l IA_l S_lk (l < 3 if Angular), D_ik = S_i . U_k.
template <int N, bool Angular>
EIGEN_ALWAYS_INLINE void projectInertia(const double* IA, const double* S, double* U, double* D) {
  const Col6 I0 = load6(IA), I1 = load6(IA + 6), I2 = load6(IA + 12);
  Col6 Uc[N];
  for (int k = 0; k < N; ++k) {
    const double* s = S + 6 * k;
    Col6 x = axpy(axpy(scaled(I0, s[0]), I1, s[1]), I2, s[2]);
    if constexpr (!Angular)
      for (int l = 3; l < 6; ++l) x = axpy(x, load6(IA + 6 * l), s[l]);
    store6(U + 6 * k, x);
    Uc[k] = x;
  }
  for (int k = 0; k < N; ++k)
    for (int i = 0; i < N; ++i) D[N * k + i] = Angular ? dot3(S + 6 * i, Uc[k]) : dot6(S + 6 * i, Uc[k]);
}

/// Ia = IA - U D^-1 U^T and pa = pA + Ia c + U D^-1 u (RBDA Table 7.1), as
/// kernels::scalar::articulatedInertia: W = U D^-1 column by column, then column j of Ia =
/// IA_j - sum_k W_k U_jk.
template <int N>
EIGEN_ALWAYS_INLINE void articulatedInertia(const double* IA, const double* pA, const double* U, const double* Dinv,
                                            const double* u, const double* c, double* Ia, double* pa) {
  Col6 Uc[N], W[N];
  for (int k = 0; k < N; ++k) Uc[k] = load6(U + 6 * k);
  for (int k = 0; k < N; ++k) {  // W_k = sum_l U_l Dinv_lk
    W[k] = scaled(Uc[0], Dinv[N * k]);
    for (int l = 1; l < N; ++l) W[k] = axpy(W[k], Uc[l], Dinv[N * k + l]);
  }
  Col6 Iac{};  // Ia c
  for (int j = 0; j < 6; ++j) {
    Col6 t = scaled(W[0], U[j]);  // (W U^T)_j = sum_k W_k U_jk
    for (int k = 1; k < N; ++k) t = axpy(t, W[k], U[6 * k + j]);
    const Col6 Iaj = load6(IA + 6 * j) - t;
    store6(Ia + 6 * j, Iaj);
    Iac = j == 0 ? scaled(Iaj, c[0]) : axpy(Iac, Iaj, c[j]);
  }
  Col6 Wu = scaled(W[0], u[0]);  // W u
  for (int k = 1; k < N; ++k) Wu = axpy(Wu, W[k], u[k]);
  store6(pa, (load6(pA) + Iac) + Wu);
}

/// out = p + I x (kernels::scalar::inertiaApply): the columns of I scaled by x, summed onto p.
EIGEN_ALWAYS_INLINE void inertiaApply(const double* I, const double* x, const double* p, double* out) {
  Col6 y = load6(p);
  for (int j = 0; j < 6; ++j) y = axpy(y, load6(I + 6 * j), x[j]);
  store6(out, y);
}

}  // namespace anthrodyn::kernels::simd128
