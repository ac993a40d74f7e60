#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <limits>
#include <string>

#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;
using anthrodyn::test::randomVector;
using anthrodyn::test::relDiff;

namespace {

ExternalForces randomForces(std::mt19937& rng, const Model& model, double scale) {
  ExternalForces f(model.nbodies());
  for (auto& fi : f) fi = randomVector(rng, 6, scale);
  return f;
}

}  // namespace

// ABA against CRBA^-1 (tau - bias): two independent O(n) / O(n^3) routes. Both are a
// few hundred flops deep per body in double precision; 1e-10 relative leaves ~4 digits
// of margin for conditioning of M on 20-body random trees. makeRandomTree cycles through
// every joint type (free root, revolute, prismatic, universal, Euler with coordinate and
// general axes, spherical, fixed), so 24 bodies contain each type at least 3 times.
TEST(Aba, MatchesCrbaOnRandomTrees) {
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    std::mt19937 rng(seed);
    const Model model = makeRandomTree(rng, 24);
    Data d1(model), d2(model);
    const VecX q = model.randomConfiguration(rng);
    const VecX v = randomVector(rng, model.nv);
    const VecX tau = randomVector(rng, model.nv, 10.0);
    const VecX a1 = aba(model, d1, q, v, tau);
    const VecX a2 = forwardDynamicsCrba(model, d2, q, v, tau);
    EXPECT_LT(relDiff(a1, a2), 1e-10) << "seed " << seed;
  }
}

// Same with external forces on every body (they enter ABA through pA, CRBA through the
// bias forces of RNEA), and on fixed-base trees (revolute root).
//
// Conditioning: a random fixed-base tree can have cond(M) ~ 1e10 (seed 23: a light body
// behind a near-degenerate chain), and then no solver can give two routes agreeing to
// 1e-10: the forward error of a backward-stable solve is ~ cond(M) eps. So the bound is
// 1e-10, or 10 cond(M) eps where that is larger -- plus a backward-error check, which
// does not depend on cond(M).
TEST(Aba, MatchesCrbaWithExternalForcesAndFixedBase) {
  int well_conditioned = 0;
  for (unsigned seed : {21u, 22u, 23u}) {
    for (bool floating : {true, false}) {
      std::mt19937 rng(seed);
      const Model model = makeRandomTree(rng, 24, floating);
      Data d1(model), d2(model);
      const VecX q = model.randomConfiguration(rng);
      const VecX v = randomVector(rng, model.nv);
      const VecX tau = randomVector(rng, model.nv, 10.0);
      const ExternalForces fext = randomForces(rng, model, 20.0);
      const VecX a1 = aba(model, d1, q, v, tau, &fext);
      const VecX a2 = forwardDynamicsCrba(model, d2, q, v, tau, &fext);
      const Eigen::SelfAdjointEigenSolver<MatX> es(d2.M, Eigen::EigenvaluesOnly);
      const double cond = es.eigenvalues().maxCoeff() / es.eigenvalues().minCoeff();
      if (cond < 1e7) ++well_conditioned;
      const double tol = std::max(1e-10, 10.0 * cond * std::numeric_limits<double>::epsilon());
      const std::string what = "seed " + std::to_string(seed) + (floating ? " floating" : " fixed base") +
                               ", cond(M) = " + std::to_string(cond);
      EXPECT_LT(relDiff(a1, a2), tol) << what;
      // Backward error of ABA: |tau - RNEA(qdd)| relative to the size of the terms RNEA
      // sums, |tau| + ||M|| |qdd|. Conditioning-free; 1e-12.
      const VecX res = tau - rnea(model, d1, q, v, a1, &fext);
      EXPECT_LT(res.norm() / (tau.norm() + es.eigenvalues().maxCoeff() * a1.norm()), 1e-12) << what;
    }
  }
  EXPECT_GE(well_conditioned, 5);  // the 1e-10 bound is what is tested, not the fallback
}

TEST(Aba, RneaInvertsAba) {
  for (unsigned seed : {11u, 12u, 13u}) {
    std::mt19937 rng(seed);
    const Model model = makeRandomTree(rng, 24);
    Data d(model);
    const VecX q = model.randomConfiguration(rng);
    const VecX v = randomVector(rng, model.nv);
    const VecX tau = randomVector(rng, model.nv, 10.0);
    const VecX a = aba(model, d, q, v, tau);
    const VecX tau2 = rnea(model, d, q, v, a);
    EXPECT_LT(relDiff(tau, tau2), 1e-10) << "seed " << seed;
    // With external forces, RNEA(q, v, ABA(q, v, tau, f), f) = tau.
    const ExternalForces fext = randomForces(rng, model, 20.0);
    const VecX af = aba(model, d, q, v, tau, &fext);
    const VecX tau3 = rnea(model, d, q, v, af, &fext);
    EXPECT_LT(relDiff(tau, tau3), 1e-10) << "seed " << seed << " with fext";
  }
}

namespace {
/// ABA against CRBA + a dense solve at five random states (seeded), to 1e-10 relative.
void expectAbaMatchesCrba(const Model& model, unsigned seed, const char* what) {
  std::mt19937 rng(seed);
  Data d1(model), d2(model);
  for (int trial = 0; trial < 5; ++trial) {
    const VecX q = model.randomConfiguration(rng);
    const VecX v = randomVector(rng, model.nv, 2.0);
    const VecX tau = randomVector(rng, model.nv, 50.0);
    const VecX a1 = aba(model, d1, q, v, tau);
    const VecX a2 = forwardDynamicsCrba(model, d2, q, v, tau);
    EXPECT_LT(relDiff(a1, a2), 1e-10) << what << " trial " << trial;
  }
}
}  // namespace

// The humanoid trees of the benchmark (Euler, universal and revolute joints about
// coordinate axes: the fast paths of Joint::calc), and the split variant whose massless
// link bodies make IA rank-deficient below the last link of each chain.
TEST(Aba, MatchesCrbaOnHumanoidTrees) {
  for (bool split : {false, true}) expectAbaMatchesCrba(makeHumanoidTree(split), 31, split ? "split" : "humanoid");
}

// The 39-DOF human of buildHuman: its joint axes are coordinate axes of both signs (-y
// flexes the hips, shoulders, elbows, wrists and ankles), so this runs the signed
// coordinate-axis paths of Joint::rotateAxes (ABA) and Joint::calc (CRBA) against each other.
TEST(Aba, MatchesCrbaOnTheHuman) { expectAbaMatchesCrba(buildHuman(HumanParams{}), 17, "human"); }

// Unsplit and split humanoids are the same mechanism: Euler "zxy" is a revolute z, x, y
// chain and universal (y, x) a revolute y, x chain, with the massless links carrying no
// inertia. Same limb angles, rates and accelerations must give the same limb torques
// (inverse dynamics: no inversion, so 1e-12).
TEST(Aba, SplitHumanoidHasTheSameLimbDynamics) {
  const Model a = makeHumanoidTree(false), b = makeHumanoidTree(true);
  ASSERT_EQ(a.nv, b.nv);
  std::mt19937 rng(41);
  // The free root differs in parametrisation (quaternion + body twist vs 3 prismatic +
  // 3 revolute), so keep the root at the identity with zero velocity and acceleration.
  VecX qa = a.neutral(), va = VecX::Zero(a.nv), aa = VecX::Zero(a.nv);
  VecX qb = b.neutral(), vb = VecX::Zero(b.nv), ab = VecX::Zero(b.nv);
  ASSERT_EQ(qa.size() - 1, qb.size());  // quaternion (4) vs 3 angles
  for (int k = 6; k < a.nv; ++k) {
    const double x = std::uniform_real_distribution<double>(-1, 1)(rng);
    qa[k + 1] = x;  // after position (3) + quaternion (4)
    qb[k] = x;
    va[k] = vb[k] = std::uniform_real_distribution<double>(-1, 1)(rng);
    aa[k] = ab[k] = std::uniform_real_distribution<double>(-1, 1)(rng);
  }
  Data da(a), db(b);
  const VecX ta = rnea(a, da, qa, va, aa), tb = rnea(b, db, qb, vb, ab);
  EXPECT_LT(relDiff(VecX(ta.tail(a.nv - 6)), VecX(tb.tail(b.nv - 6))), 1e-12);
}

// Data::groups: the O(N) recursions process one group of whole trees at a time. A scene
// of humans splits into one group per human; a forest whose trees interleave in body
// order cannot be split and stays one group; ABA equals CRBA on both.
TEST(Aba, ForestGroupsAreWholeTreesAndDoNotChangeTheResult) {
  std::mt19937 rng(11);
  Model a = makeRandomTree(rng, 8), b = makeRandomTree(rng, 8);
  // Interleaved forest: body k of a, then body k of b (parents remapped), ...
  Model inter;
  std::vector<int> ia(a.nbodies()), ib(b.nbodies());
  for (int k = 0; k < a.nbodies(); ++k) {
    ia[k] = inter.addBody(a.parent[k] < 0 ? -1 : ia[a.parent[k]], a.joints[k], a.Xtree[k], a.inertia[k],
                          "a" + std::to_string(k), "ja" + std::to_string(k));
    ib[k] = inter.addBody(b.parent[k] < 0 ? -1 : ib[b.parent[k]], b.joints[k], b.Xtree[k], b.inertia[k],
                          "b" + std::to_string(k), "jb" + std::to_string(k));
  }
  // Concatenated forest: all of a, then all of b.
  Model concat;
  std::vector<int> ca(a.nbodies()), cb(b.nbodies());
  for (int k = 0; k < a.nbodies(); ++k)
    ca[k] = concat.addBody(a.parent[k] < 0 ? -1 : ca[a.parent[k]], a.joints[k], a.Xtree[k], a.inertia[k],
                           "a" + std::to_string(k), "ja" + std::to_string(k));
  for (int k = 0; k < b.nbodies(); ++k)
    cb[k] = concat.addBody(b.parent[k] < 0 ? -1 : cb[b.parent[k]], b.joints[k], b.Xtree[k], b.inertia[k],
                           "b" + std::to_string(k), "jb" + std::to_string(k));
  const Data di(inter), dc(concat);
  EXPECT_EQ(di.groups, (std::vector<int>{0, inter.nbodies()}));
  EXPECT_EQ(dc.groups, (std::vector<int>{0, a.nbodies(), concat.nbodies()}));
  for (const Model* m : {&inter, &concat}) {
    Data d1(*m), d2(*m);
    const VecX q = m->randomConfiguration(rng);
    const VecX v = randomVector(rng, m->nv);
    const VecX tau = randomVector(rng, m->nv, 10.0);
    EXPECT_LT(relDiff(aba(*m, d1, q, v, tau), forwardDynamicsCrba(*m, d2, q, v, tau)), 1e-10);
  }
}
