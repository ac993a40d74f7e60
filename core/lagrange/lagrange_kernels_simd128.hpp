// WebAssembly SIMD (128-bit, f64x2) versions of the kernels of lagrange_kernels.hpp, for
// builds with -msimd128 (issue 17): without them the wasm build computes the factor's 3 x 3
// and 6 x 6 products one double at a time (Eigen 3.4.0 has no wasm SIMD packets). Same
// signatures as kernels::scalar::*, the reference (tests/web/kernels_check.cpp checks both to
// 1e-13 relative). Internal header: included by lagrange_kernels.hpp only.
//
// Layout: a 6-vector (a column of D, D^-1, K) is three f64x2 lanes as in
// aba_kernels_simd128.hpp (Col6); a 3-vector (a column of A^-1, W, Sl, L) is one f64x2 lane
// (rows 0, 1) and a double (row 2), Col3. Products are sums of columns scaled by splatted
// scalars, two rows per instruction.
#pragma once

#if !defined(__wasm_simd128__)
#error "lagrange_kernels_simd128.hpp needs -msimd128"
#endif

#include <wasm_simd128.h>

#include "core/algorithms/aba_kernels.hpp"  // kernels::simd128::Col6 and its helpers

namespace anthrodyn::kernels::simd128 {

/// A 3-vector: xy = rows 0, 1; z = row 2.
struct Col3 {
  v128_t xy;
  double z;
};
EIGEN_ALWAYS_INLINE Col3 load3(const double* p) { return {wasm_v128_load(p), p[2]}; }
EIGEN_ALWAYS_INLINE void store3(double* p, const Col3& x) {
  wasm_v128_store(p, x.xy);
  p[2] = x.z;
}
EIGEN_ALWAYS_INLINE double x0(const Col3& a) { return wasm_f64x2_extract_lane(a.xy, 0); }
EIGEN_ALWAYS_INLINE double x1(const Col3& a) { return wasm_f64x2_extract_lane(a.xy, 1); }
/// a s0 + b s1 + c s2
EIGEN_ALWAYS_INLINE Col3 comb3(const Col3& a, double s0, const Col3& b, double s1, const Col3& c, double s2) {
  const v128_t k0 = wasm_f64x2_splat(s0), k1 = wasm_f64x2_splat(s1), k2 = wasm_f64x2_splat(s2);
  return {wasm_f64x2_add(wasm_f64x2_add(wasm_f64x2_mul(a.xy, k0), wasm_f64x2_mul(b.xy, k1)), wasm_f64x2_mul(c.xy, k2)),
          a.z * s0 + b.z * s1 + c.z * s2};
}
EIGEN_ALWAYS_INLINE Col3 sub3(const Col3& a, const Col3& b) { return {wasm_f64x2_sub(a.xy, b.xy), a.z - b.z}; }

/// kernels::scalar::invertPivot: A^-1 and Sl^-1 in closed form (symmetricInverse3, as the
/// scalar one), W_j = A^-1 B_j, Sl_j = Dl_j - (B^T)_k W_kj, the right half of D^-1 column by
/// column, R_k = [-W Sli_k; Sli_k], and its left half from it, D^-1_j = [A^-1_j; 0] -
/// sum_k R_k W_jk (= [A^-1 - Dal W^T; Dal^T]_j with Dal = -W Sl^-1; Sl^-1 is exactly
/// symmetric).
EIGEN_ALWAYS_INLINE void invertPivot(const Mat6& D, Mat3& Ainv, Mat3& W, Mat3& Sl, Mat6& Dinv) {
  const double* d = D.data();
  double* ai = Ainv.data();
  double* w = W.data();
  double* sl = Sl.data();
  double* di = Dinv.data();
  symmetricInverse3(d, 6, ai);
  const Col3 A0 = load3(ai), A1 = load3(ai + 3), A2 = load3(ai + 6);
  Col3 Wc[3];
  for (int j = 0; j < 3; ++j) {  // W_j = A^-1 B_j, B_j = rows 0..2 of column 3 + j
    const double* b = d + 6 * (3 + j);
    Wc[j] = comb3(A0, b[0], A1, b[1], A2, b[2]);
    store3(w + 3 * j, Wc[j]);
  }
  const Col3 Bt0 = load3(d + 3), Bt1 = load3(d + 9), Bt2 = load3(d + 15);  // columns of B^T
  for (int j = 0; j < 3; ++j)  // Sl_j = Dl_j - B^T W_j
    store3(sl + 3 * j, sub3(load3(d + 6 * (3 + j) + 3), comb3(Bt0, x0(Wc[j]), Bt1, x1(Wc[j]), Bt2, Wc[j].z)));
  double sli[9];
  symmetricInverse3(sl, 3, sli);
  Col6 R[3];
  for (int k = 0; k < 3; ++k) {  // R_k = [-W Sli_k; Sli_k], column 3 + k of D^-1
    const double s0 = sli[3 * k], s1 = sli[3 * k + 1], s2 = sli[3 * k + 2];
    const Col3 t = comb3(Wc[0], s0, Wc[1], s1, Wc[2], s2);
    R[k].r[0] = wasm_f64x2_neg(t.xy);
    R[k].r[1] = wasm_f64x2_make(-t.z, s0);
    R[k].r[2] = wasm_f64x2_make(s1, s2);
    store6(di + 6 * (3 + k), R[k]);
  }
  for (int j = 0; j < 3; ++j) {  // D^-1_j = [A^-1_j; 0] - sum_k R_k W_jk
    const double w0 = w[j], w1 = w[3 + j], w2 = w[6 + j];
    const Col6 t = axpy(axpy(scaled(R[0], w0), R[1], w1), R[2], w2);
    const Col3& a = j == 0 ? A0 : j == 1 ? A1 : A2;
    Col6 c;
    c.r[0] = wasm_f64x2_sub(a.xy, t.r[0]);
    c.r[1] = wasm_f64x2_sub(wasm_f64x2_make(a.z, 0.0), t.r[1]);
    c.r[2] = wasm_f64x2_neg(t.r[2]);
    store6(di + 6 * j, c);
  }
}

/// kernels::scalar::addJointToParent: the update U = K_l L K_l^T + K sinv K^T column by column
/// (K_l = [rx; 1], L = E^T Sl E), then D_p += U. U's right half: [r x L_j; L_j] + G K_{3+j}^T
/// (G = K sinv); its left half from the right half's linear columns, column j = sum_l
/// Q_{3+l} (rx)_jl (Q = K_l L K_l^T is symmetric), plus G K_j^T.
template <int ma>
EIGEN_ALWAYS_INLINE void addJointToParent(const Transform& X, const Mat3& Sl, const Mat6N<ma>& K,
                                          const MatNN<ma>& sinv, Mat6& Dp) {
  const double* e = X.E.data();
  const double* s = Sl.data();
  const double r0 = X.r.x(), r1 = X.r.y(), r2 = X.r.z();
  // M = Sl E, then L = E^T M: L_j = sum_k (row k of E) M_kj.
  const Col3 S0 = load3(s), S1 = load3(s + 3), S2 = load3(s + 6);
  const Col3 E0{wasm_f64x2_make(e[0], e[3]), e[6]}, E1{wasm_f64x2_make(e[1], e[4]), e[7]},
      E2{wasm_f64x2_make(e[2], e[5]), e[8]};  // rows of E
  Col6 Q[3];  // linear columns 3..5 of K_l L K_l^T: [r x L_j; L_j]
  for (int j = 0; j < 3; ++j) {
    const Col3 M = comb3(S0, e[3 * j], S1, e[3 * j + 1], S2, e[3 * j + 2]);
    const Col3 L = comb3(E0, x0(M), E1, x1(M), E2, M.z);
    const double l0 = x0(L), l1 = x1(L), l2 = L.z;
    Q[j].r[0] = wasm_f64x2_make(r1 * l2 - r2 * l1, r2 * l0 - r0 * l2);
    Q[j].r[1] = wasm_f64x2_make(r0 * l1 - r1 * l0, l0);
    Q[j].r[2] = wasm_f64x2_make(l1, l2);
  }
  // Left half of Q: column j = sum_l Q_{3+l} (rx)_jl, rx = [0 -r2 r1; r2 0 -r0; -r1 r0 0].
  Col6 U[6] = {axpy(scaled(Q[1], -r2), Q[2], r1), axpy(scaled(Q[0], r2), Q[2], -r0), axpy(scaled(Q[0], -r1), Q[1], r0),
               Q[0], Q[1], Q[2]};
  if constexpr (ma > 0) {
    Col6 Kc[ma], G[ma];
    for (int k = 0; k < ma; ++k) Kc[k] = load6(K.data() + 6 * k);
    for (int k = 0; k < ma; ++k) {  // G_k = sum_l K_l sinv_lk
      G[k] = scaled(Kc[0], sinv(0, k));
      for (int l = 1; l < ma; ++l) G[k] = axpy(G[k], Kc[l], sinv(l, k));
    }
    for (int c = 0; c < 6; ++c)
      for (int k = 0; k < ma; ++k) U[c] = axpy(U[c], G[k], K(c, k));
  }
  double* dp = Dp.data();
  for (int c = 0; c < 6; ++c) store6(dp + 6 * c, load6(dp + 6 * c) + U[c]);
}

}  // namespace anthrodyn::kernels::simd128
