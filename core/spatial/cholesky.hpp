// Small dense symmetric positive-definite (SPD) solves: Cholesky A = L L^T on raw
// column-major storage, the one copy every algorithm uses (ABA's joint blocks D = S^T IA S
// and free-joint IA, Baraff's joint pivots Nc, the test-force coefficient matrix K), and the
// cofactor inverse of a 3 x 3 SPD block.
//
// Sizes: N > 0 is the size known at compile time, so the loops unroll (the 1..6 of a joint);
// N = kDynamicSize takes the size n at run time (the test-force method's m x m). `ld` is the
// leading dimension (distance between columns) of the storage: N for a packed N x N block,
// 6 for the top-left corner of a Mat6, K.rows() for a corner of a larger matrix.
//
// Plain loops, not Eigen's LLT: at these sizes Eigen's general triangular kernels cost more
// than the flops (callgrind on ABA and on Lagrange's factorisation), and an explicit inverse
// turns every later solve into one small matrix-vector product.
#pragma once

#include <cmath>

namespace anthrodyn {

constexpr int kDynamicSize = -1;

/// In-place factor A = L L^T of an n x n SPD matrix: the lower triangle of A becomes L, the
/// strict upper triangle is left as it was. Returns -1, or the index of the first pivot that
/// is not positive (the matrix is not positive definite); such a pivot is stored as
/// sqrt(pivot) (NaN or 0), so a caller that does not check sees NaN/inf propagate like a
/// singular inverse.
///
/// For a size known at compile time (N) every trip count is a constant and the pragmas unroll
/// the loops fully: without them GCC kept the free root's 6 x 6 factor rolled (~400
/// instructions for ~60 flops, callgrind on ABA). The same operations in the same order.
template <int N = kDynamicSize>
int choleskyFactor(double* A, int ld = N, int n = N) {
  const int size = N != kDynamicSize ? N : n;
  auto at = [A, ld](int r, int c) -> double& { return A[c * ld + r]; };
  int bad = -1;
#pragma GCC unroll 6
  for (int j = 0; j < size; ++j) {
    double d = at(j, j);
#pragma GCC unroll 6
    for (int k = 0; k < j; ++k) d -= at(j, k) * at(j, k);
    if (!(d > 0.0) && bad < 0) bad = j;
    at(j, j) = std::sqrt(d);
    const double inv = 1.0 / at(j, j);
#pragma GCC unroll 6
    for (int i = j + 1; i < size; ++i) {
      double x = at(i, j);
#pragma GCC unroll 6
      for (int k = 0; k < j; ++k) x -= at(i, k) * at(j, k);
      at(i, j) = x * inv;
    }
  }
  return bad;
}

/// x <- (L L^T)^-1 x with L from choleskyFactor: forward, then back substitution (unrolled
/// fully for a compile-time size, as choleskyFactor).
template <int N = kDynamicSize>
void choleskySolve(const double* L, double* x, int ld = N, int n = N) {
  const int size = N != kDynamicSize ? N : n;
  auto at = [L, ld](int r, int c) { return L[c * ld + r]; };
#pragma GCC unroll 6
  for (int i = 0; i < size; ++i) {
    double s = x[i];
#pragma GCC unroll 6
    for (int k = 0; k < i; ++k) s -= at(i, k) * x[k];
    x[i] = s / at(i, i);
  }
#pragma GCC unroll 6
  for (int i = size - 1; i >= 0; --i) {
    double s = x[i];
#pragma GCC unroll 6
    for (int k = i + 1; k < size; ++k) s -= at(k, i) * x[k];
    x[i] = s / at(i, i);
  }
}

/// Ainv = (L L^T)^-1 = L^-T L^-1 (both triangles written, exactly symmetric) with L from
/// choleskyFactor (leading dimension ldL); Ainv has leading dimension ldA. n <= 6.
template <int N = kDynamicSize>
void choleskyInverse(const double* L, double* Ainv, int ldL = N, int ldA = N, int n = N) {
  if constexpr (N != kDynamicSize) n = N;
  constexpr int kMax = N == kDynamicSize ? 6 : N;
  static_assert(kMax <= 6, "choleskyInverse: sizes up to 6 (a joint's block)");
  auto l = [L, ldL](int r, int c) { return L[c * ldL + r]; };
  double Li[kMax][kMax] = {};  // L^-1 (lower triangular), column by column
  for (int j = 0; j < n; ++j) {
    Li[j][j] = 1.0 / l(j, j);
    for (int i = j + 1; i < n; ++i) {
      double x = 0.0;
      for (int k = j; k < i; ++k) x -= l(i, k) * Li[k][j];
      Li[i][j] = x / l(i, i);
    }
  }
  for (int j = 0; j < n; ++j)  // Ainv(i, j) = sum_k Li(k, i) Li(k, j), k >= max(i, j)
    for (int i = j; i < n; ++i) {
      double x = 0.0;
      for (int k = i; k < n; ++k) x += Li[k][i] * Li[k][j];
      Ainv[j * ldA + i] = x;
      Ainv[i * ldA + j] = x;
    }
}

/// Ainv = A^-1 of an SPD n x n block (n <= 6: a joint's block) through its Cholesky factor;
/// only A's lower triangle is read, A is not modified.
/// Both column-major, leading dimensions ldIn and ldOut. Returns choleskyFactor's result.
template <int N = kDynamicSize>
int spdInverse(const double* A, double* Ainv, int ldIn = N, int ldOut = N, int n = N) {
  if constexpr (N != kDynamicSize) n = N;
  constexpr int kMax = N == kDynamicSize ? 6 : N;
  static_assert(kMax <= 6, "spdInverse: sizes up to 6 (a joint's block)");
  double L[kMax * kMax];
  for (int c = 0; c < n; ++c)
    for (int r = c; r < n; ++r) L[c * kMax + r] = A[c * ldIn + r];
  const int bad = choleskyFactor<N>(L, kMax, n);
  choleskyInverse<N>(L, Ainv, kMax, ldOut, n);
  return bad;
}

/// Inverse of a symmetric positive-definite 3 x 3 matrix by cofactors (ABA's ball-joint
/// block A, Baraff's body-pivot blocks): A column-major with leading dimension ld (its upper
/// triangle is read), Ainv packed 3 x 3 column-major (written in full).
inline void symmetricInverse3(const double* A, int ld, double* Ainv) {
  const double a00 = A[0], a01 = A[ld], a02 = A[2 * ld], a11 = A[ld + 1], a12 = A[2 * ld + 1], a22 = A[2 * ld + 2];
  const double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22, c02 = a01 * a12 - a02 * a11;
  const double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12, c22 = a00 * a11 - a01 * a01;
  const double id = 1.0 / (a00 * c00 + a01 * c01 + a02 * c02);
  Ainv[0] = id * c00, Ainv[1] = id * c01, Ainv[2] = id * c02;
  Ainv[3] = id * c01, Ainv[4] = id * c11, Ainv[5] = id * c12;
  Ainv[6] = id * c02, Ainv[7] = id * c12, Ainv[8] = id * c22;
}

}  // namespace anthrodyn
