// WebAssembly SIMD (128-bit, f64x2) versions of the pass-2 kernels of aba_kernels.hpp, for
// builds with -msimd128 (issue 17): Eigen 3.4.0 has no wasm SIMD packets, so without these
// the wasm build computes every 6 x N product one double at a time. Same signatures and
// storage as the scalar versions (column-major raw arrays); aba_kernels.hpp picks these when
// __wasm_simd128__ is defined and keeps the scalar ones callable as kernels::scalar::*
// (the reference: tests/web/kernels_check.cpp checks both to 1e-13 relative).
//
// A 6-vector (a column of IA, S, U) is three f64x2 lanes, rows (0,1), (2,3), (4,5): the
// products of Table 7.1 become sums of columns scaled by splatted scalars (U_k = IA S_k =
// sum_l IA_l S_lk), two rows per instruction. Internal header: included by aba_kernels.hpp only.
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
/// A 6 x 6 (six columns) transposed in place, 2 x 2 block by block: the block at block row
/// bi, block column bj, transposed, becomes the block at (bj, bi).
EIGEN_ALWAYS_INLINE void transpose6(Col6 m[6]) {
  Col6 t[6];
  for (int bj = 0; bj < 3; ++bj)
    for (int bi = 0; bi < 3; ++bi) {
      const v128_t x = m[2 * bj].r[bi], y = m[2 * bj + 1].r[bi];  // columns 2bj, 2bj + 1, rows 2bi, 2bi + 1
      t[2 * bi].r[bj] = wasm_i64x2_shuffle(x, y, 0, 2);              // row 2bi: (m(2bi, 2bj), m(2bi, 2bj + 1))
      t[2 * bi + 1].r[bj] = wasm_i64x2_shuffle(x, y, 1, 3);          // row 2bi + 1
    }
  for (int j = 0; j < 6; ++j) m[j] = t[j];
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

/// IA_p += X^T Ia X, pA_p += X^T pa for the translation X = [1 0; -dx 1] (RBDA eq. 2.66 with
/// E = 1), as kernels::scalar::shiftToParent, by columns: N = Ia X changes only columns 0..2,
/// N_j = Ia_j - Ia(:, 3..5) (d x e_j); then X^T Ia X = (N^T X)^T (Ia symmetric), and N^T X
/// is the same column operation on the columns of N^T = the 2 x 2-block transpose of N. The
/// result is symmetric to rounding (the scalar version mirrors its upper triangle instead).
EIGEN_ALWAYS_INLINE void shiftToParent(const double* Ia, const double* pa, const Vec3& d, double* IAp, double* pAp) {
  const double d0 = d.x(), d1 = d.y(), d2 = d.z();
  Col6 m[6];
  for (int j = 0; j < 6; ++j) m[j] = load6(Ia + 6 * j);
  auto columnOp = [&](Col6* x) {  // x <- x X: columns 0..2 only (d x e_0 = (0, d2, -d1), ...)
    const Col6 x0 = axpy(axpy(x[0], x[4], -d2), x[5], d1);
    const Col6 x1 = axpy(axpy(x[1], x[3], d2), x[5], -d0);
    const Col6 x2 = axpy(axpy(x[2], x[3], -d1), x[4], d0);
    x[0] = x0, x[1] = x1, x[2] = x2;
  };
  columnOp(m);     // N = Ia X
  transpose6(m);   // N^T
  columnOp(m);     // N^T X = X^T Ia X
  for (int j = 0; j < 6; ++j) store6(IAp + 6 * j, load6(IAp + 6 * j) + m[j]);
  const double f0 = pa[3], f1 = pa[4], f2 = pa[5];  // X^T pa = [n + d x f; f]
  pAp[0] += pa[0] + d1 * f2 - d2 * f1;
  pAp[1] += pa[1] + d2 * f0 - d0 * f2;
  pAp[2] += pa[2] + d0 * f1 - d1 * f0;
  pAp[3] += f0;
  pAp[4] += f1;
  pAp[5] += f2;
}

}  // namespace anthrodyn::kernels::simd128
