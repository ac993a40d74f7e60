// Hybrid dynamics (RBDA sec. 9.2) against ABA, RNEA and a dense partitioned solve.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "core/algorithms/aba.hpp"
#include "core/algorithms/crba.hpp"
#include "core/algorithms/hybrid.hpp"
#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;
using anthrodyn::test::randomVector;
using anthrodyn::test::randomSubset;
using anthrodyn::test::relDiff;

namespace {

// Dense reference: M qdd + b = tau, split into force DOFs F and prescribed DOFs P:
// M_FF qdd_F = tau_F - b_F - M_FP qdd_P;  tau_P = M_PF qdd_F + M_PP qdd_P + b_P.
void denseHybrid(const Model& model, const VecX& q, const VecX& v, const VecX& tau, const VecX& qdd_des,
                 const std::vector<char>& P, const ExternalForces* fext, VecX& qdd, VecX& tau_out) {
  Data d(model);
  const MatX M = crba(model, d, q);
  const VecX b = biasForces(model, d, q, v, fext);
  std::vector<int> F, Pi;
  for (int k = 0; k < model.nv; ++k) (P[k] ? Pi : F).push_back(k);
  qdd = qdd_des;
  for (int k : F) qdd[k] = 0.0;
  VecX rhs(F.size());
  MatX MFF(F.size(), F.size());
  for (size_t r = 0; r < F.size(); ++r) {
    rhs[r] = tau[F[r]] - b[F[r]] - M.row(F[r]).dot(qdd);
    for (size_t c = 0; c < F.size(); ++c) MFF(r, c) = M(F[r], F[c]);
  }
  const VecX qF = MFF.llt().solve(rhs);
  for (size_t r = 0; r < F.size(); ++r) qdd[F[r]] = qF[r];
  tau_out = M * qdd + b;
  for (int k : F) tau_out[k] = tau[k];
}

}  // namespace

TEST(Hybrid, MatchesDenseReferenceForRandomSubsets) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 6; ++trial) {
    const Model model = trial % 2 ? makeHumanoidTree() : makeRandomTree(rng, 14);
    Data data(model);
    HybridWorkspace ws(model);
    ExternalForces fext(model.nbodies());
    for (auto& f : fext) f = randomVector(rng, 6);
    for (int m = 1; m <= model.nv; m += (trial < 2 ? 1 : 5)) {
      const VecX q = model.randomConfiguration(rng);
      const VecX v = randomVector(rng, model.nv);
      const VecX tau = randomVector(rng, model.nv, 10.0);
      const VecX qdd_des = randomVector(rng, model.nv, 5.0);
      const auto P = randomSubset(rng, model.nv, m);
      hybridDynamics(model, data, ws, q, v, tau, qdd_des, P, &fext);
      VecX qdd_ref, tau_ref;
      denseHybrid(model, q, v, tau, qdd_des, P, &fext, qdd_ref, tau_ref);
      // Two exact methods in double precision on a well-conditioned tree (random
      // masses 0.5-5 kg): agreement to 1e-9 relative leaves ample room for rounding.
      EXPECT_LT(relDiff(ws.qdd, qdd_ref), 1e-9) << "trial " << trial << " m " << m;
      EXPECT_LT(relDiff(ws.tau, tau_ref), 1e-9) << "trial " << trial << " m " << m;
      // Achieved accelerations: an independent forward-dynamics call with the returned
      // forces. Its rounding error scales with the largest accelerations in the system
      // (random torques on a light hand give |qdd| up to ~1e6 rad/s^2 and cond(M) ~ 1e7),
      // so the 1e-9 is relative to max(1, |qdd|).
      const VecX a = aba(model, data, q, v, ws.tau, &fext);
      const double scale = std::max(1.0, ws.qdd.norm());
      for (int k = 0; k < model.nv; ++k) {
        if (!P[k]) continue;
        EXPECT_NEAR(a[k], qdd_des[k], 1e-9 * scale) << "trial " << trial << " m " << m << " DOF " << k;
      }
    }
  }
}

TEST(Hybrid, NothingPrescribedIsAba) {
  std::mt19937 rng(12);
  const Model model = makeHumanoidTree();
  Data data(model), d2(model);
  HybridWorkspace ws(model);
  const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv), tau = randomVector(rng, model.nv);
  hybridDynamics(model, data, ws, q, v, tau, VecX::Zero(model.nv), std::vector<char>(model.nv, 0));
  EXPECT_LT(relDiff(ws.qdd, aba(model, d2, q, v, tau)), 1e-12);
  EXPECT_EQ(ws.tau, tau);
}

// A group of trees with nothing prescribed takes aba's passes inside hybridDynamics
// (hybrid.cpp): a forest of three well-conditioned random trees (as above) with the prescribed
// DOFs in some trees only, and in none, against the dense partitioned solve, with external
// forces.
TEST(Hybrid, TreesWithNothingPrescribedMatchTheDenseReference) {
  std::mt19937 rng(21);
  const Model tree = makeRandomTree(rng, 12);
  std::vector<Model> trees(3, tree);
  for (int t = 0; t < 3; ++t) {  // (names unique across the forest)
    for (auto* names : {&trees[t].body_names, &trees[t].joint_names, &trees[t].dof_names})
      for (std::string& n : *names) n = std::to_string(t) + "/" + n;
  }
  const Model model = Model::concatenate(trees);
  Data data(model);
  ASSERT_EQ(data.groups.size(), 4u) << "one group per tree";
  const int per = model.nv / 3;
  ExternalForces fext(model.nbodies());
  for (auto& f : fext) f = randomVector(rng, 6);
  // which trees have prescribed DOFs: bit t of `mask` for tree t
  for (int mask : {0, 1, 2, 5, 6, 7}) {
    HybridWorkspace ws(model);
    const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv);
    const VecX tau = randomVector(rng, model.nv, 10.0), qdd_des = randomVector(rng, model.nv, 5.0);
    std::vector<char> P(model.nv, 0);
    for (int t = 0; t < 3; ++t)
      if (mask & (1 << t)) {
        const auto sub = randomSubset(rng, per, 1 + static_cast<int>(rng() % per));
        for (int k = 0; k < per; ++k) P[t * per + k] = sub[k];
      }
    hybridDynamics(model, data, ws, q, v, tau, qdd_des, P, &fext);
    VecX qdd_ref, tau_ref;
    denseHybrid(model, q, v, tau, qdd_des, P, &fext, qdd_ref, tau_ref);
    EXPECT_LT(relDiff(ws.qdd, qdd_ref), 1e-9) << "mask " << mask;
    EXPECT_LT(relDiff(ws.tau, tau_ref), 1e-9) << "mask " << mask;
  }
}

TEST(Hybrid, AllDofsPrescribedIsRnea) {
  std::mt19937 rng(13);
  const Model model = makeHumanoidTree();
  Data data(model), d2(model);
  HybridWorkspace ws(model);
  const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv);
  const VecX qdd = randomVector(rng, model.nv, 3.0);
  hybridDynamics(model, data, ws, q, v, VecX::Zero(model.nv), qdd, std::vector<char>(model.nv, 1));
  EXPECT_LT(relDiff(ws.tau, rnea(model, d2, q, v, qdd)), 1e-12);
  EXPECT_EQ(ws.qdd, qdd);
}

TEST(Hybrid, AllJointDofsPrescribedGivesRneaTorquesAndFreeBase) {
  std::mt19937 rng(14);
  const Model model = makeHumanoidTree();
  Data data(model), d2(model);
  HybridWorkspace ws(model);
  std::vector<char> P(model.nv, 1);
  for (int k = 0; k < 6; ++k) P[k] = 0;  // floating base stays free (zero force)
  const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv);
  const VecX qdd_des = randomVector(rng, model.nv, 3.0);
  hybridDynamics(model, data, ws, q, v, VecX::Zero(model.nv), qdd_des, P);
  const VecX tau_rnea = rnea(model, d2, q, v, ws.qdd);
  // Joint torques agree with RNEA of the resulting motion; the base force is zero.
  EXPECT_LT(relDiff(ws.tau, tau_rnea), 1e-9);
  EXPECT_LT(tau_rnea.head<6>().norm(), 1e-9 * tau_rnea.norm());
}

// The base-acceleration overload: gravity's offset gives the default call bit for bit, and
// a0 = 0 is the problem without gravity (the lock impulse's use, control/lock_impulse.hpp).
TEST(Hybrid, BaseAccelerationReplacesGravity) {
  std::mt19937 rng(15);
  Model model = makeRandomTree(rng, 12);
  Data data(model);
  HybridWorkspace ws(model), ws2(model);
  const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv);
  const VecX tau = randomVector(rng, model.nv), qdd_des = randomVector(rng, model.nv);
  const auto P = randomSubset(rng, model.nv, model.nv / 2);
  hybridDynamics(model, data, ws, q, v, tau, qdd_des, P);
  hybridDynamics(model, data, ws2, q, v, tau, qdd_des, P, nullptr, gravityOffset(model));
  EXPECT_EQ(ws.qdd, ws2.qdd);
  EXPECT_EQ(ws.tau, ws2.tau);
  hybridDynamics(model, data, ws2, q, v, tau, qdd_des, P, nullptr, Motion::Zero());
  EXPECT_GT(relDiff(ws.qdd, ws2.qdd), 1e-6);  // gravity matters in this state ...
  model.gravity.setZero();
  hybridDynamics(model, data, ws, q, v, tau, qdd_des, P);
  EXPECT_EQ(ws.qdd, ws2.qdd);  // ... and a0 = 0 is exactly the weightless problem
  EXPECT_EQ(ws.tau, ws2.tau);
}

// The base-acceleration overload: a0 = 0 is the problem without gravity (the lock impulse's
// use), and the result must differ from the one with gravity (so the check is not vacuous).
TEST(Hybrid, BaseAccelerationReplacesGravityOnTheHumanoid) {
  std::mt19937 rng(5);
  const Model model = makeHumanoidTree();
  Model weightless = model;
  weightless.gravity.setZero();
  Data data(model);
  HybridWorkspace ws0(model), ws1(model), wsg(model);
  const VecX q = model.randomConfiguration(rng);
  const VecX v = randomVector(rng, model.nv);
  const VecX tau = randomVector(rng, model.nv, 10.0);
  const VecX qdd_des = randomVector(rng, model.nv);
  const std::vector<char> presc = randomSubset(rng, model.nv, 10);
  hybridDynamics(model, data, ws0, q, v, tau, qdd_des, presc, nullptr, Motion::Zero());
  hybridDynamics(weightless, data, ws1, q, v, tau, qdd_des, presc);
  hybridDynamics(model, data, wsg, q, v, tau, qdd_des, presc);
  EXPECT_LT(relDiff(ws0.qdd, ws1.qdd), 1e-12);
  EXPECT_LT(relDiff(ws0.tau, ws1.tau), 1e-12);
  EXPECT_GT(relDiff(ws0.qdd, wsg.qdd), 1e-5);  // 1.6e-4 here
}

// torques = false (the Simulator's inner RK4 stages): the same accelerations bit for bit; the
// forces of DOFs in subtrees whose every DOF is prescribed are NaN (not computed), every other
// DOF's force is the same as with torques = true. Subtrees: every joint DOF of the humanoid
// (one free root above rigid subtrees), a limb's chain, random subsets, and everything.
TEST(Hybrid, TorquesOffLeavesOnlyWhollyPrescribedSubtreesUncomputed) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 8; ++trial) {
    const Model model = trial % 2 ? makeHumanoidTree() : makeRandomTree(rng, 12);
    const int nb = model.nbodies();
    Data data(model);
    HybridWorkspace on(model), off(model);
    ExternalForces fext(nb);
    for (auto& f : fext) f = randomVector(rng, 6);
    std::vector<char> P;
    if (trial < 2) {
      P.assign(model.nv, 1);  // every joint DOF; the root's free
      for (int k = 0; k < model.joints[0].nv; ++k) P[k] = 0;
    } else if (trial < 4) {
      P.assign(model.nv, 1);  // everything, the root too
    } else {
      P = randomSubset(rng, model.nv, model.nv / 2);
      // and one whole subtree below a random body
      const int top = 1 + static_cast<int>(rng() % (nb - 1));
      for (int i = top; i < nb; ++i) {
        int a = i;
        while (a > top) a = model.parent[a];
        if (a == top)
          for (int k = 0; k < model.joints[i].nv; ++k) P[model.idx_v[i] + k] = 1;
      }
    }
    // the wholly prescribed subtrees, leaves to root
    std::vector<char> whole(nb, 1);
    for (int i = 0; i < nb; ++i)
      for (int k = 0; k < model.joints[i].nv; ++k) whole[i] = whole[i] && P[model.idx_v[i] + k];
    for (int i = nb - 1; i > 0; --i)
      if (!whole[i] && model.parent[i] >= 0) whole[model.parent[i]] = 0;
    const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv);
    const VecX tau = randomVector(rng, model.nv, 10.0), qdd_des = randomVector(rng, model.nv, 5.0);
    hybridDynamics(model, data, on, q, v, tau, qdd_des, P, &fext, true);
    hybridDynamics(model, data, off, q, v, tau, qdd_des, P, &fext, false);
    EXPECT_EQ(on.qdd, off.qdd) << "trial " << trial;
    int skipped = 0;
    for (int i = 0; i < nb; ++i)
      for (int k = 0; k < model.joints[i].nv; ++k) {
        const int d = model.idx_v[i] + k;
        ASSERT_TRUE(std::isfinite(on.tau[d])) << "trial " << trial << " DOF " << d;
        if (whole[i]) {
          EXPECT_TRUE(std::isnan(off.tau[d])) << "trial " << trial << " DOF " << d;
          ++skipped;
        } else {
          EXPECT_EQ(off.tau[d], on.tau[d]) << "trial " << trial << " DOF " << d;
        }
      }
    EXPECT_GT(skipped, 0) << "trial " << trial;  // (the case is not vacuous)
  }
}
