// The hot fixed-size kernels of the articulated-body recursions (aba.cpp, hybrid.cpp), RBDA
// Table 7.1, pass 2, in the tree-aligned frames of aba.hpp (body and parent differ by a
// translation only):
//   projectInertia<N, Angular>  U = IA S (6 x N), D = S^T U (N x N); Angular: S = [s; 0], so
//                               U = IA(:, 0:3) s and D = s^T U(0:3, :)
//   articulatedInertia<N>       Ia = IA - U D^-1 U^T, pa = pA + Ia c + U D^-1 u
//   inertiaApply                p + I x (a body passing its whole IA on; hybrid's f = IA a + pA)
//   shiftToParent               IA_p += X^T Ia X, pA_p += X^T pa for the translation X from the
//                               parent's origin to the body's (no rotation); shiftLinearToParent
//                               the same for Ia = [0 0; 0 L] (ball joints)
//
// On column-major raw arrays (6 x 6 IA, 6 x N S and U, N x N D and Dinv, 6-vectors); the
// projections are Eigen fixed-size products (AVX2/FMA packets with -march=x86-64-v3),
// shiftToParent plain scalar code with one vectorised 6 x 6 accumulation into the parent.
// These are kernels::scalar::*, the reference; a wasm build with -msimd128 (__wasm_simd128__)
// calls instead the f64x2 versions of projectInertia,
// articulatedInertia and inertiaApply in aba_kernels_simd128.hpp (Eigen 3.4.0 has no wasm SIMD packets), with
// the same signatures: kernels::projectInertia etc. name whichever the build uses. Native
// builds use the scalar ones, unchanged.
#pragma once

#include <Eigen/Core>

#include "core/algorithms/kernel_types.hpp"
#include "core/spatial/spatial.hpp"

#if defined(__wasm_simd128__)
#include <wasm_simd128.h>
#endif

namespace anthrodyn::kernels {

/// IAp += K for two 6 x 6 column-major arrays (K 32-byte aligned): Eigen's packets natively;
/// in wasm 18 f64x2 additions written out. Eigen 3.4 has no wasm packets of its own, and
/// without them this += was 36 scalar ones (loads, adds and stores: about a third of the wasm
/// shiftToParent); the SIMD build now also gives Eigen SSE2 packets (wasm/CMakeLists.txt), which
/// would make Eigen's += f64x2 as well: the written-out form is kept, not re-measured against
/// it. The same sums either way.
EIGEN_ALWAYS_INLINE void addMat6(double* IAp, const double* K) {
#if defined(__wasm_simd128__)
  for (int k = 0; k < 36; k += 2)
    wasm_v128_store(IAp + k, wasm_f64x2_add(wasm_v128_load(IAp + k), wasm_v128_load(K + k)));
#else
  Eigen::Map<Mat6>(IAp) += Eigen::Map<const Mat6, Eigen::Aligned32>(K);
#endif
}

namespace scalar {

/// The translation congruence of pass 2 (RBDA eq. 2.66 with E = 1): a body whose origin is
/// at d from its parent's (same axes) has X = [1 0; -dx 1] from the parent's frame to its
/// own, and with Ia = [A B; B^T C] (A, C symmetric), H = dx C and G = dx B^T,
///     X^T Ia X = [A + G + G^T + H dx^T   B + H] ,   X^T pa = [n + d x f; f],
///                [(B + H)^T              C    ]
/// added to IAp, pAp (the rotation-free case of addTransformedInertiaToParent in
/// spatial.hpp). Products with dx are cross products: column j of H is d x C_j, column j of
/// G is d x (row j of B), (H dx^T)_ij = (d x row i of H)_j. The upper block is computed as
/// its upper triangle and mirrored, so IAp stays exactly symmetric. The nine cross products are
/// scalar (neither Eigen's packets nor f64x2 lanes shorten them); X^T Ia X is assembled in a
/// local and added to IAp with Eigen's packets.
EIGEN_ALWAYS_INLINE void shiftToParent(const double* Ia, const double* pa, const Vec3& d, double* IAp, double* pAp) {
  const double d0 = d.x(), d1 = d.y(), d2 = d.z();
  double H[3][3], G[3][3];  // [column][row]
  for (int j = 0; j < 3; ++j) {
    const double* C = Ia + 6 * (3 + j) + 3;  // column j of C
    H[j][0] = d1 * C[2] - d2 * C[1];
    H[j][1] = d2 * C[0] - d0 * C[2];
    H[j][2] = d0 * C[1] - d1 * C[0];
    const double b0 = Ia[18 + j], b1 = Ia[24 + j], b2 = Ia[30 + j];  // row j of B
    G[j][0] = d1 * b2 - d2 * b1;
    G[j][1] = d2 * b0 - d0 * b2;
    G[j][2] = d0 * b1 - d1 * b0;
  }
  // X^T Ia X in a local, column-major, then one vectorised IAp += (a scalar += per entry
  // was a load, an add and a store for each of the 36: a third of this function).
  alignas(32) double K[36];
  for (int i = 0; i < 3; ++i) {
    const double h0 = H[0][i], h1 = H[1][i], h2 = H[2][i];  // row i of H
    const double dh[3] = {d1 * h2 - d2 * h1, d2 * h0 - d0 * h2, d0 * h1 - d1 * h0};
    for (int j = i; j < 3; ++j) K[6 * j + i] = K[6 * i + j] = Ia[6 * j + i] + G[j][i] + G[i][j] + dh[j];
  }
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      K[6 * (3 + j) + i] = K[6 * i + 3 + j] = Ia[6 * (3 + j) + i] + H[j][i];  // B + H and its transpose
      K[6 * (3 + j) + 3 + i] = Ia[6 * (3 + j) + 3 + i];                        // C
    }
  addMat6(IAp, K);
  const double f0 = pa[3], f1 = pa[4], f2 = pa[5];
  pAp[0] += pa[0] + d1 * f2 - d2 * f1;
  pAp[1] += pa[1] + d2 * f0 - d0 * f2;
  pAp[2] += pa[2] + d0 * f1 - d1 * f0;
  pAp[3] += f0;
  pAp[4] += f1;
  pAp[5] += f2;
}

/// shiftToParent for Ia = [0 0; 0 L] (a ball joint, aba_steps.hpp) and pa = [n; f]: with
/// H = dx L, X^T Ia X = [H dx^T  H; H^T  L].
EIGEN_ALWAYS_INLINE void shiftLinearToParent(const Mat3& L, const Vec3& n, const Vec3& f, const Vec3& d, double* IAp, double* pAp) {
  const double d0 = d.x(), d1 = d.y(), d2 = d.z();
  double H[3][3];  // [column][row]
  for (int j = 0; j < 3; ++j) {
    H[j][0] = d1 * L(2, j) - d2 * L(1, j);
    H[j][1] = d2 * L(0, j) - d0 * L(2, j);
    H[j][2] = d0 * L(1, j) - d1 * L(0, j);
  }
  alignas(32) double K[36];  // X^T Ia X, then one vectorised IAp += (as shiftToParent)
  for (int i = 0; i < 3; ++i) {
    const double h0 = H[0][i], h1 = H[1][i], h2 = H[2][i];  // row i of H
    const double dh[3] = {d1 * h2 - d2 * h1, d2 * h0 - d0 * h2, d0 * h1 - d1 * h0};
    for (int j = i; j < 3; ++j) K[6 * j + i] = K[6 * i + j] = dh[j];
  }
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      K[6 * (3 + j) + i] = K[6 * i + 3 + j] = H[j][i];
      K[6 * (3 + j) + 3 + i] = L(i, j);
    }
  addMat6(IAp, K);
  pAp[0] += n.x() + d1 * f.z() - d2 * f.y();
  pAp[1] += n.y() + d2 * f.x() - d0 * f.z();
  pAp[2] += n.z() + d0 * f.y() - d1 * f.x();
  pAp[3] += f.x();
  pAp[4] += f.y();
  pAp[5] += f.z();
}

/// U = IA S and D = S^T U (RBDA Table 7.1: U_i = IA_i S_i, D_i = S_i^T U_i). Angular: rows
/// 3..5 of S are zero and are not read.
template <int N, bool Angular>
EIGEN_ALWAYS_INLINE void projectInertia(const double* IA, const double* S, double* U, double* D) {
  const Eigen::Map<const Mat6> IAm(IA);
  const Eigen::Map<const Mat6N<N>> Sm(S);
  Eigen::Map<Mat6N<N>> Um(U);
  Eigen::Map<MatNN<N>> Dm(D);
  if constexpr (Angular) {
    Um.noalias() = IAm.leftCols<3>() * Sm.template topRows<3>();
    Dm.noalias() = Sm.template topRows<3>().transpose() * Um.template topRows<3>();
  } else {
    Um.noalias() = IAm * Sm;
    Dm.noalias() = Sm.transpose() * Um;
  }
}

/// Ia = IA - U D^-1 U^T and pa = pA + Ia c + U D^-1 u (RBDA Table 7.1).
template <int N>
EIGEN_ALWAYS_INLINE void articulatedInertia(const double* IA, const double* pA, const double* U, const double* Dinv,
                                            const double* u, const double* c, double* Ia, double* pa) {
  const Eigen::Map<const Mat6N<N>> Um(U);
  const Mat6N<N> W = Um * Eigen::Map<const MatNN<N>>(Dinv);  // U D^-1
  Eigen::Map<Mat6> Iam(Ia);
  Iam = Eigen::Map<const Mat6>(IA);
  Iam.noalias() -= W * Um.transpose();
  Eigen::Map<Force> pam(pa);
  pam = Eigen::Map<const Force>(pA);
  pam.noalias() += Iam * Eigen::Map<const Motion>(c);
  pam.noalias() += W * Eigen::Map<const VecN<N>>(u);
}

/// out = p + I x for a 6 x 6 I and 6-vectors, out distinct from p and x: pa = pA + IA c of a
/// body that passes its whole inertia on (pass 2), f = pA + IA a across a joint with
/// prescribed DOFs (hybrid dynamics, pass 3).
EIGEN_ALWAYS_INLINE void inertiaApply(const double* I, const double* x, const double* p, double* out) {
  Eigen::Map<Vec6> y(out);
  y = Eigen::Map<const Vec6>(p);
  y.noalias() += Eigen::Map<const Mat6>(I) * Eigen::Map<const Vec6>(x);
}

}  // namespace scalar

using scalar::shiftLinearToParent;
using scalar::shiftToParent;
#if defined(__wasm_simd128__)
}  // namespace anthrodyn::kernels
#include "core/algorithms/aba_kernels_simd128.hpp"
namespace anthrodyn::kernels {
using simd128::articulatedInertia;
using simd128::inertiaApply;
using simd128::projectInertia;
#else
using scalar::articulatedInertia;
using scalar::inertiaApply;
using scalar::projectInertia;
#endif

}  // namespace anthrodyn::kernels
