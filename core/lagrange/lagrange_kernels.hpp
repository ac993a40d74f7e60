// The hot fixed-size kernels of Baraff's factorisation (factor.cpp, docs/lagrange.md sec. 2):
//   invertPivot          the body pivot D = [A B; B^T Dl] inverted blockwise (A^-1, W = A^-1 B,
//                        Sl = Dl - B^T W, D^-1)
//   addJointToParent<ma> eliminating a rotational joint: D_p += K sigma^-1 K^T (rank ma, K =
//                        Xup^T [Ca; W^T Ca], 6 x ma) + Xup^T blockdiag(0, Sl) Xup (its linear rows)
// These are kernels::scalar::*, the reference (Eigen fixed-size products: AVX2/FMA packets
// natively); a wasm build with -msimd128 (__wasm_simd128__) calls instead the f64x2 versions
// of lagrange_kernels_simd128.hpp (Eigen 3.4.0 has no wasm SIMD packets), with the same
// signatures: kernels::invertPivot etc. name whichever the build uses. Native builds use the
// scalar ones, unchanged (the code factor.cpp had inline). tests/web/kernels_check.cpp checks
// the two against each other to 1e-13 relative.
#pragma once

#include <Eigen/Core>

#include "core/algorithms/kernel_types.hpp"
#include "core/spatial/cholesky.hpp"
#include "core/spatial/spatial.hpp"

namespace anthrodyn::kernels {

namespace scalar {

/// Body pivot D = [A B; B^T Dl] (angular / linear 3 x 3 blocks, symmetric positive definite)
/// inverted blockwise: W = A^-1 B, the Schur complement Sl = Dl - B^T W, and
///     D^-1 = [A^-1 + W Sl^-1 W^T   -W Sl^-1]
///            [-Sl^-1 W^T            Sl^-1  ]
/// Ainv, W and Sl are kept: they give Nc^-1 of rotational joints without another inverse.
inline void invertPivot(const Mat6& D, Mat3& Ainv, Mat3& W, Mat3& Sl, Mat6& Dinv) {
  symmetricInverse3(D.data(), 6, Ainv.data());
  W.noalias() = Ainv * D.topRightCorner<3, 3>();
  Sl = D.bottomRightCorner<3, 3>();
  Sl.noalias() -= D.bottomLeftCorner<3, 3>() * W;
  Mat3 Sli;
  symmetricInverse3(Sl.data(), 3, Sli.data());
  const Mat3 Dal = -W * Sli;
  Mat3 Daa = Ainv;
  Daa.noalias() -= Dal * W.transpose();
  Dinv.topLeftCorner<3, 3>() = Daa;
  Dinv.topRightCorner<3, 3>() = Dal;
  Dinv.bottomLeftCorner<3, 3>() = Dal.transpose();
  Dinv.bottomRightCorner<3, 3>() = Sli;
}

/// Parent update of the linear rows of a rotational joint, K = Xup^T [0; 1] = [rx E^T; E^T]
/// (Xup = (E, r)): K Sl K^T = [rx L rx^T, rx L; L rx^T, L] with L = E^T Sl E.
inline void addLinearJointToParent(const Transform& X, const Mat3& Sl, Mat6& Dp) {
  const Mat3 L = X.E.transpose() * (Sl * X.E);
  Mat3 G;  // rx L: column j = r x L_j
  for (int j = 0; j < 3; ++j) G.col(j) = X.r.cross(L.col(j));
  Dp.bottomRightCorner<3, 3>() += L;
  Dp.topRightCorner<3, 3>() += G;
  Dp.bottomLeftCorner<3, 3>() += G.transpose();
  for (int j = 0; j < 3; ++j) {  // (G rx^T)_ij = (r x G^T_j)_i, symmetric
    const Vec3 c = X.r.cross(Vec3(G.row(j).transpose()));
    Dp.block<3, 1>(0, j) += c;
  }
}

/// Eliminating a rotational joint with ma rotational rows (factor.cpp, rotationalJointPivot):
/// Dp += K sinv K^T (K = Xup^T [Ca; W^T Ca], sinv = sigma^-1; nothing for ma = 0) and the
/// linear rows' K_l Sl K_l^T (addLinearJointToParent).
template <int ma>
EIGEN_ALWAYS_INLINE void addJointToParent(const Transform& X, const Mat3& Sl, const Mat6N<ma>& K,
                                          const MatNN<ma>& sinv, Mat6& Dp) {
  if constexpr (ma > 0) {
    const Mat6N<ma> G = K * sinv;
    Dp.noalias() += G * K.transpose();
  }
  addLinearJointToParent(X, Sl, Dp);
}

}  // namespace scalar

#if defined(__wasm_simd128__)
}  // namespace anthrodyn::kernels
#include "core/lagrange/lagrange_kernels_simd128.hpp"
namespace anthrodyn::kernels {
using simd128::addJointToParent;
using simd128::invertPivot;
#else
using scalar::addJointToParent;
using scalar::invertPivot;
#endif

}  // namespace anthrodyn::kernels
