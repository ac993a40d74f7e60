// Ground contacts inside the solve (core/algorithms/group_forces.hpp, ContactStage::groupForces):
// the contact stage as hybridDynamics' GroupForceSource, fed by pass 1's poses, against the
// stage's own route (kinematics -> apply -> the forces as fext), at random states of three
// humans near random grounds: the same contacts, forces, foot loads, accelerations and joint
// forces to rounding, with and without worker threads; and the Simulator's steps through it
// allocate nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/algorithms/hybrid.hpp"
#include "core/contact/contact_stage.hpp"
#include "core/human/human.hpp"
#include "core/multibody/reduce.hpp"
#include "core/sim/scenarios.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/ground_spheres.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;

namespace {

/// Humans (on buildScene's grid) near the ground: pelvis within 0.12 m of standing height, random
/// orientations within ~0.5 rad of upright, joint angles in [-0.5, 0.5] rad.
VecX threeHumansPose(const Model& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VecX q = m.neutral();
  for (int b = 0; b < m.nbodies(); ++b) {
    const Joint& J = m.joints[b];
    double* qb = q.data() + m.idx_q[b];
    if (J.type == JointType::Free) {
      qb[0] = 0.1 * u(rng);
      qb[1] = 0.1 * u(rng);
      qb[2] = 0.12 * u(rng);  // q is the offset from the standing pose (Xtree)
      Eigen::Quaterniond quat(1.0, 0.25 * u(rng), 0.25 * u(rng), 0.25 * u(rng));
      quat.normalize();
      qb[3] = quat.x(), qb[4] = quat.y(), qb[5] = quat.z(), qb[6] = quat.w();  // (x, y, z, w)
    } else {
      for (int k = 0; k < J.nq; ++k) qb[k] = 0.5 * u(rng);
    }
  }
  return q;
}

double largest(const VecX& x) { return x.cwiseAbs().maxCoeff(); }

}  // namespace

TEST(ContactInSolve, GivesTheStageRoutesContactsForcesAndAccelerations) {
  const int K = 3;
  std::vector<HumanParams> params(K);
  params[1].sex = "female";
  params[2].height = 1.55;
  params[2].mass = 60;
  const Model full = buildScene(params);
  const ContactShapes shapes = humanContactShapes(full, params);
  std::mt19937 rng(21);
  Workers workers(2);
  int contacts = 0, prescribed_total = 0, unloaded_feet = 0;
  double worst_qdd = 0.0, worst_tau = 0.0, worst_force = 0.0, worst_point = 0.0;
  for (const bool locks : {false, true}) {
    std::vector<char> locked(full.nv, 0);
    if (locks)  // knees and the left elbow welded: shapes on merged bodies
      for (int d = 0; d < full.nv; ++d) {
        const std::string& n = full.dof_names[d];
        if (n.find("knee") != std::string::npos || n.find("l_elbow") != std::string::npos) locked[d] = 1;
      }
    const ReducedModel r = reduceModel(full, locked, threeHumansPose(full, rng), true);
    const Model& m = r.model;
    ContactStage stage(full, r, shapes, nullptr), inside(full, r, shapes, nullptr);
    const ContactSettings s;
    Data d_stage(m), d_in(m), d_threads(m);
    d_threads.useWorkers(&workers);
    HybridWorkspace ws_stage(m), ws_in(m), ws_threads(m);
    ExternalForces fext(m.nbodies());
    for (int trial = 0; trial < 400; ++trial) {
      VecX qf = threeHumansPose(full, rng), q(m.nq), v(m.nv);
      gatherState(r, qf, test::randomVector(rng, full.nv), q, v);
      const Ground g = test::randomGround(rng, 0.15, 0.05);  // tilted up to ~0.15 rad
      const bool record = trial % 2 == 0;
      // a random half of the DOFs prescribed (the free roots' too, now and then)
      std::vector<char> prescribed(m.nv, 0);
      std::bernoulli_distribution half(0.5);
      for (int k = 0; k < m.nv; ++k) prescribed[k] = half(rng);
      if (trial % 3 == 1) {  // the second human with nothing prescribed: aba's passes for its group
        const int b = d_in.groups[1], e = d_in.groups[2];
        std::fill(prescribed.begin() + m.idx_v[b], prescribed.begin() + (e < m.nbodies() ? m.idx_v[e] : m.nv), 0);
      }
      const VecX tau = test::randomVector(rng, m.nv, 20.0), qdd_des = test::randomVector(rng, m.nv, 5.0);
      for (char p : prescribed) prescribed_total += p;
      // the stage's route
      for (auto& f : fext) f.setZero();
      stage.kinematics(d_stage, q, v, g, s, record, false);
      stage.apply(d_stage, g, s, fext, record);
      hybridDynamics(m, d_stage, ws_stage, q, v, tau, qdd_des, prescribed, &fext);
      // inside the solve, on the calling thread and on two threads
      ASSERT_TRUE(inside.inSolve(g, s));
      inside.beginInSolve(g, s, record);
      hybridDynamics(m, d_in, ws_in, q, v, tau, qdd_des, prescribed, nullptr, true, &inside);
      inside.endInSolve();
      const double sq = 1.0 + largest(ws_stage.qdd), st = 1.0 + largest(ws_stage.tau);
      worst_qdd = std::max(worst_qdd, largest(ws_in.qdd - ws_stage.qdd) / sq);
      worst_tau = std::max(worst_tau, largest(ws_in.tau - ws_stage.tau) / st);
      if (!record) {
        inside.beginInSolve(g, s, false);
        hybridDynamics(m, d_threads, ws_threads, q, v, tau, qdd_des, prescribed, nullptr, true, &inside);
        inside.endInSolve();
        // the groups' forces go to their own bodies only: threads change nothing, bit for bit
        ASSERT_TRUE((ws_threads.qdd.array() == ws_in.qdd.array()).all()) << "trial " << trial;
        continue;
      }
      ASSERT_EQ(inside.contactCount(), stage.contactCount()) << "trial " << trial;
      contacts += stage.contactCount();
      for (int k = 0; k < stage.contactCount(); ++k) {
        const Contact &a = stage.contacts()[k], &b = inside.contacts()[k];
        ASSERT_EQ(a.shape, b.shape) << "trial " << trial << " contact " << k;
        ASSERT_EQ(a.body, b.body);
        EXPECT_NEAR(a.depth, b.depth, 1e-14);
        worst_point = std::max({worst_point, (a.point - b.point).norm(), (a.point_body - b.point_body).norm()});
        worst_force = std::max(worst_force, (a.force() - b.force()).norm() / std::max(1.0, a.force().norm()));
      }
      for (size_t f = 0; f < stage.footLoads().size(); ++f) {
        const FootLoad &a = stage.footLoads()[f], &b = inside.footLoads()[f];
        EXPECT_EQ(a.contacts, b.contacts);
        EXPECT_LT((a.force - b.force).norm(), 1e-9 * std::max(1.0, a.force.norm()));
        EXPECT_LT((a.cop - b.cop).norm(), 1e-12) << "trial " << trial << " foot " << f;
        unloaded_feet += a.contacts == 0;
      }
    }
  }
  std::printf("contacts %d, unloaded feet %d; worst relative differences: qdd %.3g, tau %.3g, contact force %.3g; "
              "point %.3g m\n", contacts, unloaded_feet, worst_qdd, worst_tau, worst_force, worst_point);
  EXPECT_GT(contacts, 1500);  // the check is not empty: many contacts, many feet off the ground
  EXPECT_GT(unloaded_feet, 500);
  EXPECT_GT(prescribed_total, 10000);
  EXPECT_LT(worst_qdd, 1e-12);
  EXPECT_LT(worst_tau, 1e-12);
  // (a contact force is stiff in its depth: the depth's rounding, ~1e-16 m, over depths of a
  // few microns)
  EXPECT_LT(worst_force, 1e-11);
  EXPECT_LT(worst_point, 1e-14);
}

// The Simulator takes the route with ground contacts alone under ABA's hybrid solve: two
// standing humans' steps (RK4 and semi-implicit Euler) allocate nothing and keep them standing.
TEST(ContactInSolve, SimulatorStepsAllocateNothing) {
  for (const IntegratorType integ : {IntegratorType::RK4, IntegratorType::SemiImplicitEuler}) {
    auto sim = makeScenario("stand", 2);
    sim->setIntegrator(integ);
    sim->setControl(sim->dofIndex("h1/l_wrist_flexion"), ControlMode::Free);  // (not all prescribed)
    sim->step(3);
    const Counts c = countAllocations([&] { sim->step(20); });
    EXPECT_EQ(c.news, 0);
    EXPECT_EQ(c.mallocs, 0);
    EXPECT_GE(sim->contactCount(), 16);
  }
}
