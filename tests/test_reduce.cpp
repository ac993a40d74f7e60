// reduceModel: locked DOFs welded, bodies merged, partly locked joints split (reduce.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "core/algorithms/aba.hpp"
#include "core/algorithms/hybrid.hpp"
#include "core/algorithms/kinematics.hpp"
#include "core/multibody/reduce.hpp"
#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;
using anthrodyn::test::randomVector;
using anthrodyn::test::relDiff;

namespace {

std::vector<char> randomLocks(std::mt19937& rng, const Model& m) {
  std::vector<char> locked(m.nv, 0);
  for (int d = 0; d < m.nv; ++d) locked[d] = m.dofHasCoordinate(d) && rng() % 2;
  return locked;
}

std::vector<PointForce> randomPointForces(std::mt19937& rng, const Model& m, int n) {
  std::vector<PointForce> f(n);
  for (auto& e : f) {
    e.body = static_cast<int>(rng() % m.nbodies());
    e.point_body = randomVector(rng, 3, 0.3);
    e.force_world = randomVector(rng, 3, 5.0);
  }
  return f;
}

int countFixedChildren(const Model& m) {
  int n = 0;
  for (int i = 0; i < m.nbodies(); ++i) n += m.joints[i].type == JointType::Fixed && m.parent[i] >= 0;
  return n;
}

}  // namespace

// Locking is the same physics as prescribing zero acceleration at zero velocity of the
// locked DOFs: the reduced model's ABA equals the full model's hybrid dynamics, on random
// trees with every joint type, random (also partial universal/Euler) locks and external
// point forces -- with partial joints split (massless chain links) and kept whole.
TEST(ReduceModel, LockedEqualsPrescribedZeroAcceleration) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 8; ++trial) {
    const Model full = makeRandomTree(rng, 15 + trial, trial % 2 == 0);
    const std::vector<char> locked = randomLocks(rng, full);
    const VecX q = full.randomConfiguration(rng);
    VecX v = randomVector(rng, full.nv);
    for (int d = 0; d < full.nv; ++d)
      if (locked[d]) v[d] = 0.0;
    const VecX tau = randomVector(rng, full.nv, 5.0);
    const std::vector<PointForce> pf = randomPointForces(rng, full, 4);
    // Full model: hybrid dynamics with the locked DOFs prescribed at zero acceleration.
    Data fd(full);
    forwardKinematics(full, fd, q);
    ExternalForces fext(full.nbodies());
    pointForcesOnBodies(pf, fd.X0, fext);
    HybridWorkspace hws(full);
    hybridDynamics(full, fd, hws, q, v, tau, VecX::Zero(full.nv), locked, &fext);
    for (bool split : {true, false}) {
      const ReducedModel r = reduceModel(full, locked, q, split);
      const Model& m = r.model;
      VecX qr(m.nq), vr(m.nv), taur(m.nv);
      gatherState(r, q, v, qr, vr);
      for (int k = 0; k < m.nv; ++k) taur[k] = tau[r.vmap[k]];
      Data rd(m);
      forwardKinematics(m, rd, qr);
      ExternalForces fr(m.nbodies());
      pointForcesOnReducedBodies(r, pf, rd.X0, fr);
      HybridWorkspace rws(m);  // kept-locked DOFs (split == false) held at zero acceleration
      hybridDynamics(m, rd, rws, qr, vr, taur, VecX::Zero(m.nv), r.kept_locked, &fr);
      VecX expect(m.nv);
      for (int k = 0; k < m.nv; ++k) expect[k] = hws.qdd[r.vmap[k]];
      EXPECT_LT(relDiff(rws.qdd, expect), 1e-9) << "trial " << trial << " split " << split;
      if (split) {
        EXPECT_EQ(std::count(r.kept_locked.begin(), r.kept_locked.end(), 1), 0);
        Data ad(m);
        EXPECT_LT(relDiff(aba(m, ad, qr, vr, taur, &fr), expect), 1e-9) << "trial " << trial;
      }
    }
  }
}

TEST(ReduceModel, BodyAndDofCountsAreExact) {
  // root (free) -> Euler "zxy" -> revolute -> universal, every body with mass.
  std::mt19937 rng(3);
  Model full;
  full.addBody(-1, Joint::free(), Transform(), randomInertia(rng), "root", "root_j");
  full.addBody(0, Joint::euler("zxy"), Transform::translation(Vec3(0, 0, 0.2)), randomInertia(rng), "e", "e_j");
  full.addBody(1, Joint::revolute(Vec3::UnitY()), Transform::translation(Vec3(0, 0, 0.3)), randomInertia(rng), "r", "r_j");
  full.addBody(2, Joint::universal(Vec3::UnitX(), Vec3::UnitY()), Transform::translation(Vec3(0, 0, 0.3)),
               randomInertia(rng), "u", "u_j");
  const VecX q = full.randomConfiguration(rng);
  auto reduce = [&](std::vector<int> lockedDofs, bool split) {
    std::vector<char> locked(full.nv, 0);
    for (int d : lockedDofs) locked[d] = 1;
    return reduceModel(full, locked, q, split);
  };
  {  // nothing locked: the same tree
    const ReducedModel r = reduce({}, true);
    EXPECT_EQ(r.model.nbodies(), 4);
    EXPECT_EQ(r.model.nv, full.nv);
    EXPECT_EQ(r.model.nq, full.nq);
    for (int k = 0; k < full.nv; ++k) EXPECT_EQ(r.vmap[k], k);
    for (int k = 0; k < full.nq; ++k) EXPECT_EQ(r.qmap[k], k);
  }
  {  // Euler middle axis locked: two revolute links (the first massless); the revolute
     // (locked) merges into the second link, the universal hangs from it.
    const ReducedModel r = reduce({7, 9}, true);
    ASSERT_EQ(r.model.nbodies(), 4);
    EXPECT_EQ(r.model.body_names, (std::vector<std::string>{"root", "e#0", "e#1", "u"}));
    EXPECT_EQ(r.model.joints[1].type, JointType::Revolute);
    EXPECT_EQ(r.model.joints[2].type, JointType::Revolute);
    EXPECT_EQ(r.model.inertia[1].m, 0.0);
    EXPECT_NEAR(r.model.inertia[2].m, full.inertia[1].m + full.inertia[2].m, 1e-12);
    EXPECT_EQ(r.model.parent[3], 2);
    EXPECT_EQ(r.model.nv, 6 + 2 + 2);
    EXPECT_EQ(r.body, (std::vector<int>{0, 2, 2, 3}));
    EXPECT_EQ(r.model.dof_names[6], full.dof_names[6]);
    EXPECT_EQ(r.model.dof_names[7], full.dof_names[8]);
  }
  {  // Euler first axis locked: the two free axes stay one universal joint (one body).
    const ReducedModel r = reduce({6}, true);
    EXPECT_EQ(r.model.nbodies(), 4);
    EXPECT_EQ(r.model.joints[1].type, JointType::Universal);
    EXPECT_EQ(r.model.nv, full.nv - 1);
  }
  {  // the same kept whole (Lagrange path): all DOFs stay, the locked one marked
    const ReducedModel r = reduce({6}, false);
    EXPECT_EQ(r.model.nbodies(), 4);
    EXPECT_EQ(r.model.nv, full.nv);
    EXPECT_EQ(r.kept_locked[6], 1);
    EXPECT_EQ(std::count(r.kept_locked.begin(), r.kept_locked.end(), 1), 1);
  }
  {  // everything but the root locked: one rigid body carrying the whole mass
    const ReducedModel r = reduce({6, 7, 8, 9, 10, 11}, true);
    ASSERT_EQ(r.model.nbodies(), 1);
    EXPECT_EQ(r.model.nv, 6);
    EXPECT_NEAR(r.model.totalMass(), full.totalMass(), 1e-12);
  }
  // Random trees: fixed joints always fold; without locks the DOFs are kept one to one.
  std::mt19937 rng2(4);
  for (int trial = 0; trial < 4; ++trial) {
    const Model m = makeRandomTree(rng2, 20);
    const ReducedModel r = reduceModel(m, std::vector<char>(m.nv, 0), m.neutral(), true);
    EXPECT_EQ(r.model.nbodies(), m.nbodies() - countFixedChildren(m));
    EXPECT_EQ(r.model.nv, m.nv);
    EXPECT_NEAR(r.model.totalMass(), m.totalMass(), 1e-12);
  }
  // The humanoid with every joint DOF locked: a single rigid body (docs/control.md).
  const Model h = makeHumanoidTree();
  std::vector<char> all(h.nv, 0);
  for (int d = 6; d < h.nv; ++d) all[d] = 1;
  EXPECT_EQ(reduceModel(h, all, h.neutral(), true).model.nbodies(), 1);
}

TEST(ReduceModel, StateMapsRoundTrip) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 5; ++trial) {
    const Model full = makeRandomTree(rng, 18);
    // the last trial locks nothing: the maps are the identity and the states map by copies
    const std::vector<char> locked = trial < 4 ? randomLocks(rng, full) : std::vector<char>(full.nv, 0);
    const VecX q = full.randomConfiguration(rng), v = randomVector(rng, full.nv);
    const ReducedModel r = reduceModel(full, locked, q, trial % 2 == 0);
    if (trial == 4) EXPECT_TRUE(r.identity);
    if (r.model.nv < full.nv) EXPECT_FALSE(r.identity);
    // The maps cover exactly the kept coordinates and DOFs, each once.
    const std::set<int> vs(r.vmap.begin(), r.vmap.end()), qs(r.qmap.begin(), r.qmap.end());
    EXPECT_EQ(static_cast<int>(vs.size()), r.model.nv);
    EXPECT_EQ(static_cast<int>(qs.size()), r.model.nq);
    for (int d = 0; d < full.nv; ++d)
      if (!vs.count(d)) {
        EXPECT_TRUE(locked[d]) << d;
      }
    VecX qr(r.model.nq), vr(r.model.nv);
    gatherState(r, q, v, qr, vr);
    VecX q2 = q, v2 = v;
    scatterState(r, qr, vr, q2, v2);
    EXPECT_EQ(q2, q);
    EXPECT_EQ(v2, v);
    // Scatter writes only the kept entries.
    VecX q3 = VecX::Constant(full.nq, 7.0), v3 = VecX::Constant(full.nv, 7.0);
    scatterState(r, qr, vr, q3, v3);
    for (int d = 0; d < full.nv; ++d) EXPECT_EQ(v3[d], vs.count(d) ? v[d] : 7.0);
    for (int k = 0; k < r.model.nv; ++k) EXPECT_EQ(r.coordinate[k], r.model.qIndexOfDof(k));
  }
}

// A point force moved to the reduced body carrying its body is the same world wrench.
TEST(ReduceModel, PointForcesKeepTheirWorldWrench) {
  std::mt19937 rng(9);
  const Model full = makeRandomTree(rng, 16);
  const std::vector<char> locked = randomLocks(rng, full);
  const VecX q = full.randomConfiguration(rng);
  const ReducedModel r = reduceModel(full, locked, q, true);
  VecX qr(r.model.nq), vr(r.model.nv);
  gatherState(r, q, VecX::Zero(full.nv), qr, vr);
  Data fd(full), rd(r.model);
  forwardKinematics(full, fd, q);
  forwardKinematics(r.model, rd, qr);
  for (int i = 0; i < full.nbodies(); ++i) {  // the reduced body's pose carries the full body's
    const Transform X = r.X_body[i] * rd.X0[r.body[i]];
    EXPECT_LT((X.E - fd.X0[i].E).norm(), 1e-12) << i;
    EXPECT_LT((X.r - fd.X0[i].r).norm(), 1e-12) << i;
  }
  const std::vector<PointForce> pf = randomPointForces(rng, full, 6);
  ExternalForces ff(full.nbodies()), fr(r.model.nbodies());
  pointForcesOnBodies(pf, fd.X0, ff);
  pointForcesOnReducedBodies(r, pf, rd.X0, fr);
  Force wf = Force::Zero(), wr = Force::Zero();
  for (int i = 0; i < full.nbodies(); ++i) wf += fd.X0[i].applyTransposeForce(ff[i]);
  for (int b = 0; b < r.model.nbodies(); ++b) wr += rd.X0[b].applyTransposeForce(fr[b]);
  EXPECT_LT((wf - wr).norm(), 1e-12 * (1.0 + wf.norm()));
}

TEST(ReduceModel, BadArgumentsThrow) {
  const Model m = makeHumanoidTree();
  EXPECT_THROW(reduceModel(m, std::vector<char>(m.nv - 1, 0), m.neutral(), true), std::invalid_argument);
  EXPECT_THROW(reduceModel(m, std::vector<char>(m.nv, 0), VecX::Zero(3), true), std::invalid_argument);
  std::vector<char> root(m.nv, 0);
  root[2] = 1;  // a free-joint DOF has no coordinate
  try {
    reduceModel(m, root, m.neutral(), true);
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(m.dof_names[2]), std::string::npos) << e.what();
  }
}
