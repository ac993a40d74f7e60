// Non-negative least squares (core/mocap/nnls.hpp): the KKT conditions on random problems,
// an exactly solvable one, a problem whose unconstrained optimum is negative, bad input.
#include <gtest/gtest.h>

#include <random>

#include "core/mocap/nnls.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;

TEST(Nnls, RandomProblemsMeetTheKktConditions) {
  // x* solves min |Ax - b|, x >= 0 iff x >= 0, w = A^T (b - A x) <= 0, and w_j = 0 where x_j > 0.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const int m = 3 + trial % 17, n = 2 + (trial * 7) % 23;
    const MatX A = MatX::NullaryExpr(m, n, [&]() { return std::normal_distribution<double>()(rng); });
    const VecX b = VecX::NullaryExpr(m, [&]() { return std::normal_distribution<double>()(rng); });
    VecX x;
    const double res = nnls(A, b, x);
    ASSERT_EQ(x.size(), n);
    EXPECT_NEAR(res, (A * x - b).norm(), 1e-12);
    const VecX w = A.transpose() * (b - A * x);
    const double scale = 1e-9 * std::max(1.0, A.norm() * b.norm());
    for (int j = 0; j < n; ++j) {
      EXPECT_GE(x[j], 0.0) << trial;
      EXPECT_LE(w[j], scale) << trial << " " << j;
      if (x[j] > 0) {
        EXPECT_NEAR(w[j], 0.0, scale) << trial << " " << j;
      }
    }
  }
}

TEST(Nnls, ExactAndActiveCases) {
  // b in the positive cone: zero residual, the generating weights come back.
  MatX A(3, 3);
  A << 1, 0, 1, 0, 1, 1, 0, 0, 1;
  const VecX x0 = (VecX(3) << 0.5, 2.0, 1.5).finished();
  VecX x;
  EXPECT_LT(nnls(A, A * x0, x), 1e-12);
  EXPECT_LT((x - x0).norm(), 1e-12);
  // The unconstrained optimum (-1, 2) is infeasible: the answer clamps x0 and refits x1.
  MatX B = MatX::Identity(2, 2);
  nnls(B, (VecX(2) << -1.0, 2.0).finished(), x);
  EXPECT_DOUBLE_EQ(x[0], 0.0);
  EXPECT_NEAR(x[1], 2.0, 1e-14);
}

TEST(Nnls, BadInput) {
  VecX x;
  EXPECT_THROW(nnls(MatX::Identity(2, 2), VecX::Ones(3), x), std::invalid_argument);
  MatX A = MatX::Identity(2, 2);
  A(0, 1) = std::nan("");
  EXPECT_THROW(nnls(A, VecX::Ones(2), x), std::invalid_argument);
}
