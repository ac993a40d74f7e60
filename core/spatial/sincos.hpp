// sin and cos of one angle together, for the joint transforms of every dynamics call.
//
// Cephes' sin.c / cos.c (S. L. Moshier, "Methods and Programs for Mathematical Functions",
// 1989): reduction to an octant with pi/4 split in three parts (Cody-Waite), then the
// minimax polynomials of sin and cos on [-pi/4, pi/4]; the two share the reduction.
// Peak error about 1 ulp for |x| < 2^30; beyond that (and for NaN/inf) std::sin/std::cos.
// Why not std::sin/cos: glibc's sincos took 110 instructions a call, 9 % of ABA on the
// human (callgrind), and Emscripten's musl versions are slower still; one polynomial also
// makes native and WebAssembly runs agree bit for bit here.
#pragma once

#include <cmath>

namespace anthrodyn {

/// Always inlined (GCC and Clang; ABA's pass 1 calls it once per joint axis): out of line it
/// cost 107 instructions per ABA call on the human (callgrind, 20 863 -> 20 756).
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
inline void sinCos(double x, double& s, double& c) {
  const double ax = std::fabs(x);
  if (!(ax < 1073741824.0)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  constexpr double kFourOverPi = 1.27323954473516268615;
  constexpr double DP1 = 7.85398125648498535156e-1, DP2 = 3.77489470793079817668e-8,
                   DP3 = 2.69515142907905952645e-15;
  double y = std::floor(ax * kFourOverPi);
  long j = static_cast<long>(y);
  if (j & 1) {  // map to the even octant above: z in [-pi/4, pi/4]
    j += 1;
    y += 1.0;
  }
  j &= 7;
  const double z = ((ax - y * DP1) - y * DP2) - y * DP3;
  const double zz = z * z;
  const double sp =
      z + z * zz *
              ((((((1.58962301576546568060e-10 * zz - 2.50507477628578072866e-8) * zz + 2.75573136213857245213e-6) *
                    zz -
                1.98412698295895385996e-4) *
                   zz +
               8.33333333332211858878e-3) *
                  zz -
              1.66666666666666307295e-1));
  const double cp =
      1.0 - 0.5 * zz +
      zz * zz *
          (((((-1.13585365213876817300e-11 * zz + 2.08757008419747316778e-9) * zz - 2.75573141792967388112e-7) * zz +
             2.48015872888517045348e-5) *
                zz -
            1.38888888888730564116e-3) *
               zz +
           4.16666666666665929218e-2);
  double sn, cs;
  switch (j) {  // x = y pi/4 + z, y = j (mod 8)
    case 0: sn = sp; cs = cp; break;
    case 2: sn = cp; cs = -sp; break;
    case 4: sn = -sp; cs = -cp; break;
    default: sn = -cp; cs = sp; break;
  }
  s = x < 0.0 ? -sn : sn;
  c = cs;
}

}  // namespace anthrodyn
