// Prescribed dynamics: every Algorithm x AccelerationSolver against hybrid ABA
// (prescribed_dynamics.hpp).
#include <gtest/gtest.h>

#include <algorithm>

#include "core/algorithms/aba.hpp"
#include "core/algorithms/rnea.hpp"
#include "core/control/prescribed_dynamics.hpp"
#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"

#include "tests/alloc_counter.hpp"

namespace {  // every test of this file (closed at its end)

using namespace anthrodyn;
using anthrodyn::test::randomVector;
using anthrodyn::test::relDiff;

namespace {

const Algorithm kAlgorithms[] = {Algorithm::ABA, Algorithm::CRBA, Algorithm::Lagrange};
const AccelerationSolver kSolvers[] = {AccelerationSolver::Hybrid, AccelerationSolver::TestForce};

DofTargets randomTargets(std::mt19937& rng, int nv, int m) {
  DofTargets t(nv);
  t.tau = randomVector(rng, nv, 5.0);
  t.qdd = randomVector(rng, nv, 2.0);
  t.prescribed = test::randomSubset(rng, nv, m);
  return t;
}

}  // namespace

TEST(PrescribedDynamics, EveryAlgorithmAndSolverAgreesWithHybridAba) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 6; ++trial) {
    const Model model = trial % 2 ? makeHumanoidTree() : makeRandomTree(rng, 14);
    const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv);
    ExternalForces fext(model.nbodies());
    for (auto& f : fext) f = randomVector(rng, 6);
    for (int m : {0, 1, model.nv / 3, model.nv - 6, model.nv}) {
      const DofTargets t = randomTargets(rng, model.nv, m);
      PrescribedDynamics ref(model, Algorithm::ABA, AccelerationSolver::Hybrid);
      ASSERT_EQ(ref(model, q, v, t, &fext), m);
      // The reference itself: RNEA with its accelerations reproduces its forces.
      Data d(model);
      EXPECT_LT(relDiff(rnea(model, d, q, v, ref.qdd(), &fext), ref.tau()), 1e-9);
      for (int k = 0; k < model.nv; ++k) {
        if (t.prescribed[k]) {
          EXPECT_EQ(ref.qdd()[k], t.qdd[k]);
        } else {
          EXPECT_EQ(ref.tau()[k], t.tau[k]);
        }
      }
      for (Algorithm a : kAlgorithms)
        for (AccelerationSolver s : kSolvers) {
          PrescribedDynamics pd(model, a, s);
          EXPECT_EQ(pd(model, q, v, t, &fext), m);
          // Rounding scales with the largest acceleration/force (cond(M) ~ 1e6 here).
          const double sa = std::max(1.0, ref.qdd().cwiseAbs().maxCoeff());
          const double st = std::max(1.0, ref.tau().cwiseAbs().maxCoeff());
          EXPECT_LT((pd.qdd() - ref.qdd()).cwiseAbs().maxCoeff(), 1e-9 * sa)
              << algorithmName(a) << " " << accelerationSolverName(s) << " m " << m << " trial " << trial;
          EXPECT_LT((pd.tau() - ref.tau()).cwiseAbs().maxCoeff(), 1e-9 * st)
              << algorithmName(a) << " " << accelerationSolverName(s) << " m " << m << " trial " << trial;
          for (int k = 0; k < model.nv; ++k)
            if (t.prescribed[k]) {
              EXPECT_EQ(pd.qdd()[k], t.qdd[k]);  // exact by construction
            }
        }
    }
  }
}

// One workspace reused across prescribed sets and solvers (as the Simulator does at every
// stage): nothing of an earlier call's prescription may leak into the next.
TEST(PrescribedDynamics, ReuseAcrossPrescriptionsAndSolvers) {
  std::mt19937 rng(16);
  const Model model = makeHumanoidTree();
  const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv);
  for (Algorithm a : kAlgorithms) {
    PrescribedDynamics pd(model, a);
    for (int call = 0; call < 6; ++call) {
      const DofTargets t = randomTargets(rng, model.nv, call % 3 == 2 ? 0 : 4 + 5 * call);
      const AccelerationSolver s = call % 2 ? AccelerationSolver::TestForce : AccelerationSolver::Hybrid;
      pd.setSolver(s);
      pd(model, q, v, t);
      PrescribedDynamics ref(model, Algorithm::ABA);
      ref(model, q, v, t);
      const double sa = std::max(1.0, ref.qdd().cwiseAbs().maxCoeff());
      EXPECT_LT((pd.qdd() - ref.qdd()).cwiseAbs().maxCoeff(), 1e-9 * sa)
          << algorithmName(a) << " " << accelerationSolverName(s) << " call " << call;
    }
  }
}

// Nothing prescribed: plain forward dynamics, the given forces back.
TEST(PrescribedDynamics, NothingPrescribedIsForwardDynamics) {
  std::mt19937 rng(18);
  const Model model = makeHumanoidTree();
  const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv);
  const DofTargets t = randomTargets(rng, model.nv, 0);
  Data d(model);
  const VecX a = aba(model, d, q, v, t.tau);
  for (Algorithm alg : kAlgorithms) {
    PrescribedDynamics pd(model, alg, AccelerationSolver::TestForce, 0);
    pd(model, q, v, t);
    EXPECT_EQ(pd.tau(), t.tau);
    EXPECT_LT(relDiff(pd.qdd(), a), 1e-10) << algorithmName(alg);
  }
}

TEST(PrescribedDynamics, NoAllocationAfterTheFirstCall) {
  std::mt19937 rng(19);
  const Model model = makeHumanoidTree();
  const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv);
  ExternalForces fext(model.nbodies(), Force::Zero());
  const DofTargets t0 = randomTargets(rng, model.nv, 0), t = randomTargets(rng, model.nv, 11);
  for (Algorithm a : kAlgorithms)
    for (AccelerationSolver s : kSolvers) {
      PrescribedDynamics pd(model, a, s, 11);
      pd(model, q, v, t, &fext, 0.1);  // first call: CRBA sizes its dense matrices
      pd(model, q, v, t0, &fext, 0.1);
      const Counts n = countAllocations([&] {
        pd(model, q, v, t, &fext, 0.2);
        pd(model, q, v, t0, &fext, 0.2);
      });
      EXPECT_EQ(n.news, 0) << algorithmName(a) << " " << accelerationSolverName(s);
      EXPECT_EQ(n.mallocs, 0) << algorithmName(a) << " " << accelerationSolverName(s);
    }
}

TEST(PrescribedDynamics, TestForceCapacityAndSolverSwitch) {
  std::mt19937 rng(20);
  const Model model = makeHumanoidTree();
  const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv);
  const DofTargets t = randomTargets(rng, model.nv, 5);
  PrescribedDynamics pd(model, Algorithm::ABA, AccelerationSolver::TestForce, 4);
  EXPECT_THROW(pd(model, q, v, t), std::runtime_error);  // 5 > capacity 4
  pd.setSolver(AccelerationSolver::TestForce, 5);
  EXPECT_EQ(pd(model, q, v, t), 5);
  const VecX tf = pd.tau();
  pd.setSolver(AccelerationSolver::Hybrid);
  EXPECT_EQ(pd.solver(), AccelerationSolver::Hybrid);
  pd(model, q, v, t);
  EXPECT_LT(relDiff(pd.tau(), tf), 1e-9);
  EXPECT_EQ(accelerationSolverFromName("test-force"), AccelerationSolver::TestForce);
  EXPECT_EQ(accelerationSolverFromName(accelerationSolverName(AccelerationSolver::Hybrid)), AccelerationSolver::Hybrid);
  EXPECT_THROW(accelerationSolverFromName("magic"), std::invalid_argument);
}

TEST(PrescribedDynamics, Targets) {
  DofTargets t(5);
  t.tau.setOnes();
  t.qdd.setOnes();
  t.prescribed[1] = t.prescribed[3] = 1;
  EXPECT_EQ(t.prescribedCount(), 2);
  t.clear();
  EXPECT_EQ(t.prescribedCount(), 0);
  EXPECT_EQ(t.tau.norm() + t.qdd.norm(), 0.0);
}

}  // namespace
