// Test-force method: achieved accelerations, agreement with hybrid dynamics, RNEA.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "core/algorithms/aba.hpp"
#include "core/algorithms/crba.hpp"
#include "core/algorithms/hybrid.hpp"
#include "core/control/test_force.hpp"
#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;
using anthrodyn::test::randomVector;
using anthrodyn::test::randomSubset;
using anthrodyn::test::relDiff;

TEST(TestForce, AchievesDesiredAccelerationsAndMatchesHybrid) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 4; ++trial) {
    const Model model = trial % 2 ? makeHumanoidTree() : makeRandomTree(rng, 12);
    Data data(model), dh(model);
    HybridWorkspace ws(model);
    TestForceSolver tf(model.nv);
    ExternalForces fext(model.nbodies());
    for (auto& f : fext) f = randomVector(rng, 6);
    for (int m = 1; m <= model.nv; m += (trial < 2 ? 1 : 4)) {
      const VecX q = model.randomConfiguration(rng);
      const VecX v = randomVector(rng, model.nv);
      const VecX tau = randomVector(rng, model.nv, 10.0);
      const VecX qdd_des = randomVector(rng, model.nv, 5.0);
      const auto P = randomSubset(rng, model.nv, m);
      auto fd = [&](const VecX& t, VecX& a) { a = aba(model, data, q, v, t, &fext); };
      tf.solve(fd, tau, qdd_des, P);
      ASSERT_EQ(tf.prescribedCount(), m);
      // Achieved: an independent forward-dynamics call with the returned forces. Rounding
      // scales with the largest accelerations in the system (random torques on a light
      // hand give |qdd| ~ 1e6, cond(M) ~ 1e7), so 1e-9 relative to max(1, |qdd|).
      const VecX a = aba(model, data, q, v, tf.tau(), &fext);
      const double scale = std::max(1.0, tf.qdd().norm());
      for (int k = 0; k < model.nv; ++k) {
        if (P[k]) { EXPECT_NEAR(a[k], qdd_des[k], 1e-9 * scale) << "m " << m << " DOF " << k; } 
        else { EXPECT_EQ(tf.tau()[k], tau[k]); }
      }
      EXPECT_LT(relDiff(tf.qdd(), a), 1e-9);
      hybridDynamics(model, dh, ws, q, v, tau, qdd_des, P, &fext);
      EXPECT_LT(relDiff(tf.qdd(), ws.qdd), 1e-9) << "trial " << trial << " m " << m;
      EXPECT_LT(relDiff(tf.tau(), ws.tau), 1e-9) << "trial " << trial << " m " << m;
    }
  }
}

TEST(TestForce, CoefficientMatrixIsTheInverseMassMatrixOnThePrescribedDofs) {
  // K = G M^-1 G^T with G the rows of the identity selecting the prescribed DOFs, i.e. the
  // P x P block of M^-1: compared with CRBA's M inverted densely (the solver symmetrises
  // K's rounding, so symmetry alone would prove nothing), and positive definite.
  std::mt19937 rng(22);
  const Model model = makeHumanoidTree();
  Data data(model);
  TestForceSolver tf(model.nv);
  const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv);
  const auto P = randomSubset(rng, model.nv, 10);
  auto fd = [&](const VecX& t, VecX& a) { a = aba(model, data, q, v, t); };
  tf.solve(fd, VecX::Zero(model.nv), VecX::Zero(model.nv), P);
  const MatX K = tf.coefficientMatrix();
  ASSERT_EQ(K.rows(), 10);
  const MatX Minv = crba(model, data, q).llt().solve(MatX::Identity(model.nv, model.nv));
  std::vector<int> idx;
  for (int k = 0; k < model.nv; ++k)
    if (P[k]) idx.push_back(k);
  MatX Kref(10, 10);
  for (int r = 0; r < 10; ++r)
    for (int j = 0; j < 10; ++j) Kref(r, j) = Minv(idx[r], idx[j]);
  // Two routes to M^-1 (ABA differences with a scaled test force vs a dense Cholesky of
  // CRBA's M, cond(M) ~ 1e6-1e7): agreement to 1e-8 relative.
  EXPECT_LT(relDiff(K, Kref), 1e-8);
  Eigen::SelfAdjointEigenSolver<MatX> es(K);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
}

TEST(TestForce, AllJointDofsPrescribedGivesRneaTorques) {
  std::mt19937 rng(23);
  const Model model = makeHumanoidTree();
  Data data(model);
  TestForceSolver tf(model.nv);
  std::vector<char> P(model.nv, 1);
  for (int k = 0; k < 6; ++k) P[k] = 0;
  const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv);
  const VecX qdd_des = randomVector(rng, model.nv, 3.0);
  auto fd = [&](const VecX& t, VecX& a) { a = aba(model, data, q, v, t); };
  tf.solve(fd, VecX::Zero(model.nv), qdd_des, P);
  const VecX tau_rnea = rnea(model, data, q, v, tf.qdd());
  EXPECT_LT(relDiff(tf.tau(), tau_rnea), 1e-9);
}
