// The step's array kernels (core/spatial/array_ops.hpp), native versions, against plain loops
// bit for bit; tests/web/kernels_check.cpp checks the WebAssembly SIMD versions the same way.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "core/spatial/array_ops.hpp"

namespace {

using namespace anthrodyn;

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(ArrayOps, CopyAndAddScaledAreThePlainLoopsBitForBit) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-30, 30);
  for (int n = 0; n <= 41; ++n) {
    double x[42], y[42], out[42], xi[42];
    for (int k = 0; k < 42; ++k) x[k] = std::ldexp(U(rng), expo(rng)), y[k] = std::ldexp(U(rng), expo(rng));
    const double a = std::ldexp(U(rng), expo(rng));
    std::fill(out, out + 42, 7.0);
    copyDoubles(x, n, out);
    for (int k = 0; k < 42; ++k) EXPECT_TRUE(sameBits(out[k], k < n ? x[k] : 7.0)) << n << " " << k;
    std::fill(out, out + 42, 7.0);
    addScaledDoubles(x, y, a, n, out);
    std::copy(x, x + 42, xi);
    addScaledDoubles(xi, y, a, n, xi);  // in place
    for (int k = 0; k < 42; ++k) {
      EXPECT_TRUE(sameBits(out[k], k < n ? x[k] + y[k] * a : 7.0)) << n << " " << k;
      EXPECT_TRUE(sameBits(xi[k], k < n ? x[k] + y[k] * a : x[k])) << n << " " << k;
    }
  }
}

TEST(ArrayOps, AllFiniteFindsOneNanOrInfinityAnywhere) {
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  const double extremes[] = {-0.0, 4.9406564584124654e-324, 1.7976931348623157e308, -1.7976931348623157e308};
  for (int n = 0; n <= 13; ++n) {
    double x[13];
    for (int k = 0; k < 13; ++k) x[k] = 0.5 * k - 3.0;
    EXPECT_TRUE(allFiniteDoubles(x, n)) << n;
    for (int k = 0; k < n; ++k) {
      const double keep = x[k];
      for (double e : extremes) {
        x[k] = e;
        EXPECT_TRUE(allFiniteDoubles(x, n)) << n << " " << k << " " << e;
      }
      for (double e : bad) {
        x[k] = e;
        EXPECT_FALSE(allFiniteDoubles(x, n)) << n << " " << k << " " << e;
      }
      x[k] = keep;
    }
  }
}

}  // namespace
