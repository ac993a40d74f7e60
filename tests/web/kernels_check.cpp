// The WebAssembly SIMD kernels (core/algorithms/aba_kernels_simd128.hpp,
// core/lagrange/lagrange_kernels_simd128.hpp) against the scalar reference (kernels::scalar,
// aba_kernels.hpp, lagrange_kernels.hpp), in WebAssembly: compiled with -msimd128 by the
// emscripten tree (target anthrodyn_kernels_check, wasm/CMakeLists.txt, not in `all`) and run
// under Node by `scripts/web.sh test`:
//
//   node build-wasm/wasm/anthrodyn_kernels_check.js
//
// Random inputs shaped like pass 2's (IA symmetric positive definite, D^-1 the inverse of
// the D the projection gives), every SIMD kernel (shiftToParent has none) and every joint size
// the recursions instantiate. Error of an output = max |simd - scalar| over the array,
// relative to the size of what was summed: max |scalar| for the products U and D, and for
// the differences of Table 7.1 the magnitude of their terms, max (|IA| + |U| |D^-1| |U|^T)
// for Ia, max (|pA| + |Ia| |c| + |U| |D^-1| |u|) for pa (Ia itself can be all cancellation:
// S square and invertible gives Ia = 0 exactly, rounding noise in both versions). Each must
// be <= 1e-13. An angular S gets NaN in its unread rows 3..5: reading them would show. Exit
// status 1 on any failure; one line per kernel with its worst error.
//
// The Lagrange factor's kernels: invertPivot on pivots shaped like the factor's (a body
// inertia plus joint updates: symmetric positive definite, moderately conditioned), each
// output relative to its own max |scalar| (an inverse's rounding grows with the condition
// number: the pivots drawn here have cond(D) < 1e3 or are redrawn); addJointToParent<ma>
// for ma = 0..3 with a random rotation and offset, error relative to the magnitude of the
// terms, max (|Dp| + |K_l| |L| |K_l|^T + |K| |sigma^-1| |K|^T), K_l = [rx; 1], |L| =
// |E|^T |Sl| |E|.
//
// The step's array kernels (core/spatial/array_ops.hpp: copies, y + a x, the finite check)
// against plain loops, bit for bit (checkArrayOps).
//
// Eigen's own products on its SSE2 packets (the SIMD build compiles Eigen with -msse2,
// wasm/CMakeLists.txt): a result written back over its operand, t = R v; v = t, against plain
// loops, for the fixed sizes where a packet and a scalar tail meet (3) and a whole number of
// packets (2, 6). Without wasm/compat/emmintrin.h, LLVM 14's WebAssembly back end stores t's
// tail before it loads the operand for t's packet (docs/benchmarks.md "Eigen's SSE2 packets in
// WebAssembly"), and this check fails.
#if !defined(__wasm_simd128__)
#error "kernels_check.cpp checks the -msimd128 kernels: compile it with -msimd128"
#endif

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "core/algorithms/aba_kernels.hpp"
#include "core/lagrange/lagrange_kernels.hpp"
#include "core/spatial/array_ops.hpp"

namespace {

using namespace anthrodyn;
namespace K = anthrodyn::kernels;

constexpr double kTol = 1e-13;
constexpr int kTrials = 500;
std::mt19937 rng(17);
std::uniform_real_distribution<double> U(-1.0, 1.0);
int failures = 0;  // (report() counts)

/// max |a - ref| / scale (scale <= 0: max |ref|); NaN anywhere counts as infinite.
double relErr(const double* a, const double* ref, int n, double scale = 0.0) {
  double err = 0.0, refmax = 0.0;
  for (int i = 0; i < n; ++i) {
    const double e = std::abs(a[i] - ref[i]);
    err = std::isnan(e) ? std::numeric_limits<double>::infinity() : std::max(err, e);
    refmax = std::max(refmax, std::abs(ref[i]));
  }
  if (scale <= 0.0) scale = refmax;
  return scale > 0.0 ? err / scale : err;
}

struct Worst {
  std::string name;
  double err = 0.0;
  void add(double e) { err = std::isnan(e) ? std::numeric_limits<double>::infinity() : std::max(err, e); }
  void report() const {
    const bool ok = err <= kTol;
    std::printf("%-34s worst relative error %.2e over %d random inputs: %s\n", name.c_str(), err, kTrials,
                ok ? "ok" : "FAIL (> 1e-13)");
    if (!ok) ++failures;
  }
};

/// A random symmetric positive-definite 6 x 6 of inertia-like scale (M M^T + 0.1).
Mat6 randomSpd() {
  Mat6 M;
  for (int i = 0; i < 36; ++i) M.data()[i] = U(rng);
  return M * M.transpose() + 0.1 * Mat6::Identity();
}

/// A 6 x N S; Angular: rows 3..5 NaN (the kernels must not read them).
template <int N, bool Angular>
kernels::Mat6N<N> randomS() {
  kernels::Mat6N<N> S;
  for (int i = 0; i < 6 * N; ++i) S.data()[i] = U(rng);
  if (Angular) S.template bottomRows<3>().setConstant(std::numeric_limits<double>::quiet_NaN());
  return S;
}

template <int N, bool Angular>
void checkProjection() {
  Worst wU{"projectInertia<" + std::to_string(N) + (Angular ? ", angular> U" : ", general> U")};
  Worst wD{"projectInertia<" + std::to_string(N) + (Angular ? ", angular> D" : ", general> D")};
  for (int t = 0; t < kTrials; ++t) {
    const Mat6 IA = randomSpd();
    const auto S = randomS<N, Angular>();
    double U0[6 * N], D0[N * N], U1[6 * N], D1[N * N];
    K::scalar::projectInertia<N, Angular>(IA.data(), S.data(), U0, D0);
    K::simd128::projectInertia<N, Angular>(IA.data(), S.data(), U1, D1);
    wU.add(relErr(U1, U0, 6 * N));
    wD.add(relErr(D1, D0, N * N));
  }
  wU.report();
  wD.report();
}

/// IA, U, D^-1 and the inputs of articulatedInertia as pass 2 has them (scalar projection).
template <int N>
void articulatedInputs(Mat6& IA, double* Uk, double* Dinv) {
  IA = randomSpd();
  const auto S = randomS<N, false>();
  double D[N * N];
  K::scalar::projectInertia<N, false>(IA.data(), S.data(), Uk, D);
  Eigen::Map<kernels::MatNN<N>> out(Dinv);
  out = Eigen::Map<const kernels::MatNN<N>>(D).inverse();
}

template <int N>
void checkArticulated() {
  Worst wI{"articulatedInertia<" + std::to_string(N) + "> Ia"};
  Worst wp{"articulatedInertia<" + std::to_string(N) + "> pa"};
  for (int t = 0; t < kTrials; ++t) {
    Mat6 IA;
    double Uk[6 * N], Dinv[N * N], u[N], pA[6], c[6];
    articulatedInputs<N>(IA, Uk, Dinv);
    for (int k = 0; k < N; ++k) u[k] = 10.0 * U(rng);
    for (int k = 0; k < 6; ++k) pA[k] = 10.0 * U(rng), c[k] = U(rng);
    double Ia0[36], pa0[6], Ia1[36], pa1[6];
    K::scalar::articulatedInertia<N>(IA.data(), pA, Uk, Dinv, u, c, Ia0, pa0);
    K::simd128::articulatedInertia<N>(IA.data(), pA, Uk, Dinv, u, c, Ia1, pa1);
    // The magnitudes of the terms (Eigen, dense): |IA| + |U| |D^-1| |U|^T and
    // |pA| + |Ia| |c| + |U| |D^-1| |u|.
    using M6N = kernels::Mat6N<N>;
    const M6N Uabs = Eigen::Map<const M6N>(Uk).cwiseAbs();
    const M6N Wabs = Uabs * Eigen::Map<const kernels::MatNN<N>>(Dinv).cwiseAbs();
    const double sI = (IA.cwiseAbs() + Wabs * Uabs.transpose()).maxCoeff();
    const double sp = (Eigen::Map<const Vec6>(pA).cwiseAbs() + Eigen::Map<const Mat6>(Ia0).cwiseAbs() *
                       Eigen::Map<const Vec6>(c).cwiseAbs() + Wabs * Eigen::Map<const kernels::VecN<N>>(u).cwiseAbs())
                          .maxCoeff();
    wI.add(relErr(Ia1, Ia0, 36, sI));
    wp.add(relErr(pa1, pa0, 6, sp));
  }
  wI.report();
  wp.report();
}

/// inertiaApply: p + I x with I symmetric positive definite (a body's IA), error relative to
/// max (|p| + |I| |x|).
void checkInertiaApply() {
  Worst w{"inertiaApply"};
  for (int t = 0; t < kTrials; ++t) {
    const Mat6 I = randomSpd();
    double x[6], p[6], y0[6], y1[6];
    for (int k = 0; k < 6; ++k) x[k] = U(rng), p[k] = 10.0 * U(rng);
    K::scalar::inertiaApply(I.data(), x, p, y0);
    K::simd128::inertiaApply(I.data(), x, p, y1);
    const double scale =
        (Eigen::Map<const Vec6>(p).cwiseAbs() + I.cwiseAbs() * Eigen::Map<const Vec6>(x).cwiseAbs()).maxCoeff();
    w.add(relErr(y1, y0, 6, scale));
  }
  w.report();
}

/// A random pivot like the factor's: an SPD 6 x 6 with cond < 1e3 (redrawn otherwise).
Mat6 randomPivot() {
  for (;;) {
    const Mat6 D = randomSpd();
    const Eigen::SelfAdjointEigenSolver<Mat6> es(D, Eigen::EigenvaluesOnly);
    if (es.eigenvalues()(5) < 1e3 * es.eigenvalues()(0)) return D;
  }
}

void checkInvertPivot() {
  Worst wA{"invertPivot A^-1"}, wW{"invertPivot W"}, wS{"invertPivot Sl"}, wD{"invertPivot D^-1"};
  for (int t = 0; t < kTrials; ++t) {
    const Mat6 D = randomPivot();
    Mat3 A0, W0, S0, A1, W1, S1;
    Mat6 Di0, Di1;
    K::scalar::invertPivot(D, A0, W0, S0, Di0);
    K::simd128::invertPivot(D, A1, W1, S1, Di1);
    wA.add(relErr(A1.data(), A0.data(), 9));
    wW.add(relErr(W1.data(), W0.data(), 9));
    wS.add(relErr(S1.data(), S0.data(), 9));
    wD.add(relErr(Di1.data(), Di0.data(), 36));
  }
  wA.report();
  wW.report();
  wS.report();
  wD.report();
}

template <int ma>
void checkJointToParent() {
  Worst w{"addJointToParent<" + std::to_string(ma) + "> Dp"};
  for (int t = 0; t < kTrials; ++t) {
    Transform X;
    X.E = Eigen::Quaterniond(U(rng), U(rng), U(rng), U(rng)).normalized().toRotationMatrix();
    X.r = 0.4 * Vec3(U(rng), U(rng), U(rng));
    Mat3 M3;
    for (int i = 0; i < 9; ++i) M3.data()[i] = U(rng);
    const Mat3 Sl = M3 * M3.transpose() + 0.1 * Mat3::Identity();
    kernels::Mat6N<ma> Kc;
    kernels::MatNN<ma> sinv;
    for (int i = 0; i < 6 * ma; ++i) Kc.data()[i] = U(rng);
    if constexpr (ma > 0) {
      kernels::MatNN<ma> Ms;
      for (int i = 0; i < ma * ma; ++i) Ms.data()[i] = U(rng);
      sinv = Ms * Ms.transpose() + 0.1 * kernels::MatNN<ma>::Identity();
    }
    const Mat6 Dp = randomSpd();
    Mat6 D0 = Dp, D1 = Dp;
    K::scalar::addJointToParent<ma>(X, Sl, Kc, sinv, D0);
    K::simd128::addJointToParent<ma>(X, Sl, Kc, sinv, D1);
    Eigen::Matrix<double, 6, 3> Kl;
    Kl << 0.0, -X.r[2], X.r[1], X.r[2], 0.0, -X.r[0], -X.r[1], X.r[0], 0.0, Mat3::Identity();
    const Mat3 Labs = X.E.cwiseAbs().transpose() * Sl.cwiseAbs() * X.E.cwiseAbs();
    Mat6 scale = Dp.cwiseAbs() + Kl.cwiseAbs() * Labs * Kl.cwiseAbs().transpose();
    if constexpr (ma > 0) scale += Kc.cwiseAbs() * sinv.cwiseAbs() * Kc.cwiseAbs().transpose();
    w.add(relErr(D1.data(), D0.data(), 36, scale.maxCoeff()));
  }
  w.report();
}

/// out = R in, written back over in (the pattern reduce.cpp and ground_reaction.cpp have).
/// noinline: the product is compiled as a function of its own, as in the core.
template <int N>
__attribute__((noinline)) void productInPlace(const Eigen::Matrix<double, N, N>& R, Eigen::Matrix<double, N, 1>& v) {
  const Eigen::Matrix<double, N, 1> t = R * v;
  v = t;
}
template <int N>
__attribute__((noinline)) void productInPlaceDirect(const Eigen::Matrix<double, N, N>& R,
                                                    Eigen::Matrix<double, N, 1>& v) {
  v = R * v;  // Eigen evaluates a product into a temporary first (it assumes aliasing)
}

template <int N>
void checkEigenInPlace() {
  Worst w{"Eigen R v written back, N = " + std::to_string(N)};
  for (int t = 0; t < kTrials; ++t) {
    Eigen::Matrix<double, N, N> R;
    Eigen::Matrix<double, N, 1> v, ref, a, b;
    for (int i = 0; i < N * N; ++i) R.data()[i] = U(rng);
    for (int i = 0; i < N; ++i) v[i] = U(rng);
    for (int i = 0; i < N; ++i) {
      ref[i] = 0.0;
      for (int k = 0; k < N; ++k) ref[i] += R(i, k) * v[k];
    }
    a = v;
    productInPlace<N>(R, a);
    b = v;
    productInPlaceDirect<N>(R, b);
    w.add(std::max(relErr(a.data(), ref.data(), N), relErr(b.data(), ref.data(), N)));
  }
  w.report();
}


/// The step's array kernels (core/spatial/array_ops.hpp) against plain loops, bit for bit,
/// for every length 0..41 (whole packets and a scalar tail): copyDoubles and addScaledDoubles
/// (out of place, and in place over either operand) must leave the entry past n alone;
/// allFiniteDoubles must be false with one NaN or infinity at any position and true for
/// finite extremes (-0, the smallest subnormal, +-DBL_MAX).
void checkArrayOps() {
  int bad = 0;
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  std::uniform_int_distribution<int> expo(-30, 30);
  for (int n = 0; n <= 41; ++n)
    for (int t = 0; t < 20; ++t) {
      double x[42], y[42], out[42], ref[42];
      for (int k = 0; k < 42; ++k) {
        x[k] = std::ldexp(U(rng), expo(rng));
        y[k] = std::ldexp(U(rng), expo(rng));
      }
      const double a = std::ldexp(U(rng), expo(rng));
      const double sentinel = 12345.0;
      std::fill(out, out + 42, sentinel);
      copyDoubles(x, n, out);
      for (int k = 0; k < 42; ++k) bad += !same(out[k], k < n ? x[k] : sentinel);
      for (int k = 0; k < n; ++k) ref[k] = x[k] + y[k] * a;
      std::fill(out, out + 42, sentinel);
      addScaledDoubles(x, y, a, n, out);
      for (int k = 0; k < 42; ++k) bad += !same(out[k], k < n ? ref[k] : sentinel);
      double xi[42], yi[42];
      std::copy(x, x + 42, xi);
      std::copy(y, y + 42, yi);
      addScaledDoubles(xi, y, a, n, xi);  // out = x
      addScaledDoubles(x, yi, a, n, yi);  // out = y
      for (int k = 0; k < 42; ++k) bad += !same(xi[k], k < n ? ref[k] : x[k]) + !same(yi[k], k < n ? ref[k] : y[k]);
      bad += !allFiniteDoubles(x, n);
      const double extremes[] = {-0.0, 4.9406564584124654e-324, 1.7976931348623157e308, -1.7976931348623157e308};
      for (int k = 0; k < n; ++k) {
        const double keep = x[k];
        for (double e : extremes) {
          x[k] = e;
          bad += !allFiniteDoubles(x, n);
        }
        for (double e : {nan, inf, -inf}) {
          x[k] = e;
          bad += allFiniteDoubles(x, n);
        }
        x[k] = keep;
      }
    }
  std::printf("%-34s %s\n", "copy, addScaled, allFinite", bad == 0 ? "bit for bit the plain loops: ok" : "FAIL");
  if (bad) ++failures;
}

}  // namespace

int main() {
  // The names the recursions call are the SIMD ones in this build.
  const bool dispatched = &K::projectInertia<2, true> == &K::simd128::projectInertia<2, true> &&
                          &K::articulatedInertia<3> == &K::simd128::articulatedInertia<3> &&
                          &K::inertiaApply == &K::simd128::inertiaApply &&
                          &K::invertPivot == &K::simd128::invertPivot &&
                          &K::addJointToParent<2> == &K::simd128::addJointToParent<2>;
  std::printf("kernels::projectInertia, articulatedInertia, inertiaApply, invertPivot, addJointToParent are the "
              "simd128 ones: %s\n",
              dispatched ? "yes" : "NO");
  if (!dispatched) ++failures;
#ifdef EIGEN_VECTORIZE_SSE2
  std::printf("Eigen's SSE2 packets: yes\n");
#else
  std::printf("Eigen's SSE2 packets: NO (the SIMD build compiles Eigen with -msse2)\n");
  ++failures;
#endif
  checkArrayOps();
  checkEigenInPlace<2>();
  checkEigenInPlace<3>();
  checkEigenInPlace<6>();
  checkProjection<1, true>();
  checkProjection<2, true>();
  checkProjection<3, true>();
  checkProjection<1, false>();  // the general sizes aba and hybrid instantiate
  checkProjection<2, false>();
  checkProjection<3, false>();
  checkProjection<4, false>();
  checkProjection<5, false>();
  checkProjection<6, false>();
  checkArticulated<1>();
  checkArticulated<2>();
  checkArticulated<3>();
  checkArticulated<4>();
  checkArticulated<5>();
  checkArticulated<6>();
  checkInertiaApply();
  checkInvertPivot();
  checkJointToParent<0>();  // Euler joints
  checkJointToParent<1>();  // universal
  checkJointToParent<2>();  // revolute
  checkJointToParent<3>();  // fixed joints; prescribed DOFs add rotational rows (ma = m - 3)
  std::printf("%s\n", failures == 0 ? "kernels_check: all kernels agree with the scalar path to 1e-13"
                                    : "kernels_check: FAILED");
  return failures == 0 ? 0 : 1;
}
