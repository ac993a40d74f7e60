// The contact stage in the Simulator (core/contact/contact_stage.*, core/sim/simulator.cpp):
// compliant ground contact carries a resting body and a standing human, the same forces under
// every method, and no allocation in the step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/algorithms/kinematics.hpp"
#include "core/algorithms/momentum.hpp"
#include "core/algorithms/rnea.hpp"
#include "core/contact/collision.hpp"
#include "core/human/human.hpp"
#include "core/sim/scenarios.hpp"
#include "core/sim/simulator.hpp"
#include "tests/ground_spheres.hpp"
#include "tests/lying_heap.hpp"
#include "tests/alloc_counter.hpp"

namespace {  // every test of this file (closed at its end)

using namespace anthrodyn;

constexpr double kGravity = 9.81;

/// A 2 kg box (0.3 x 0.2 x 0.1 m) on a free joint with a contact sphere of radius 2 cm at each
/// bottom corner, the spheres just touching the ground z = 0.
std::unique_ptr<Simulator> restingBox(double mass, double& weight) {
  Model m;
  const Vec3 half(0.15, 0.1, 0.05);
  const Mat3 Ic = (mass / 3.0) * Vec3(half.y() * half.y() + half.z() * half.z(), half.x() * half.x() + half.z() * half.z(),
                                      half.x() * half.x() + half.y() * half.y())
                                     .asDiagonal();
  m.addBody(-1, Joint::free(), Transform(), Inertia::fromMassComInertia(mass, Vec3::Zero(), Ic), "box", "root");
  m.gravity = Vec3(0, 0, -kGravity);
  auto sim = std::make_unique<Simulator>(m);
  const double r = 0.02;
  std::vector<Vec3> corners;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) corners.push_back(Vec3(sx * (half.x() - r), sy * (half.y() - r), -half.z() + r));
  const ContactShapes shapes = test::groundSpheres(0, corners, r);
  sim->setContactShapes(shapes);
  Ground g;
  g.enabled = true;
  sim->setGround(g);
  VecX q = sim->model().neutral();
  q[2] = half.z();  // the spheres touch z = 0
  sim->setState(q, VecX::Zero(6));
  weight = mass * kGravity;
  return sim;
}

double totalVerticalForce(const Simulator& sim) {
  double fn = 0.0;
  for (int k = 0; k < sim.contactCount(); ++k) fn += sim.contacts()[k].force().z();
  return fn;
}

/// Monotone-chain convex hull (counter-clockwise) of 2-D points.
std::vector<Eigen::Vector2d> hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

/// Distance of x inside the convex polygon h (counter-clockwise), negative outside.
double insideBy(const std::vector<Eigen::Vector2d>& h, const Eigen::Vector2d& x) {
  double d = HUGE_VAL;
  for (size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d e = h[(i + 1) % h.size()] - h[i];
    d = std::min(d, (e.x() * (x - h[i]).y() - e.y() * (x - h[i]).x()) / e.norm());
  }
  return d;
}

TEST(ContactStage, RestingBodyNormalForceIsItsWeight) {
  for (IntegratorType integ : {IntegratorType::RK4, IntegratorType::SemiImplicitEuler})
    for (Algorithm alg : {Algorithm::ABA, Algorithm::Lagrange}) {
      double weight = 0.0;
      auto sim = restingBox(2.0, weight);
      sim->setIntegrator(integ);
      sim->setAlgorithm(alg);
      sim->step(1500);  // 1.5 s: the compliant bounce has died out
      ASSERT_EQ(sim->contactCount(), 4);
      EXPECT_NEAR(totalVerticalForce(*sim) / weight, 1.0, 1e-4) << algorithmName(alg) << " " << integratorName(integ);
      // At rest on four equal corners: every corner carries a quarter, no friction.
      for (int k = 0; k < 4; ++k) {
        const Contact& c = sim->contacts()[k];
        EXPECT_NEAR(c.normal_force / (0.25 * weight), 1.0, 1e-3);
        EXPECT_LT(c.friction.norm(), 1e-6 * weight);
        EXPECT_LE(c.friction.norm(), sim->ground().friction * c.normal_force);
      }
      // The foot load of the box is the same total, its centre of pressure the box's centre.
      ASSERT_EQ(sim->footLoads().size(), 1u);
      EXPECT_NEAR(sim->footLoads()[0].force.z() / weight, 1.0, 1e-4);
      EXPECT_NEAR(sim->footLoads()[0].cop.head<2>().norm(), 0.0, 1e-6);
      EXPECT_NEAR(sim->footLoads()[0].cop.z(), 0.0, 1e-15);
      // Resting penetration of a sphere: (f_n / k)^(1/p).
      const double d = std::pow(0.25 * weight / sim->contactSettings().compliant.stiffness, 1.0 / 1.5);
      EXPECT_NEAR(sim->contacts()[0].depth / d, 1.0, 1e-3);
    }
}

TEST(ContactStage, GroundOffOrAboveTheBodyGivesNoContact) {
  double weight = 0.0;
  auto sim = restingBox(2.0, weight);
  Ground g = sim->ground();
  g.enabled = false;
  sim->setGround(g);
  sim->step(10);
  EXPECT_EQ(sim->contactCount(), 0);
  EXPECT_NEAR(sim->acceleration()[5], -kGravity, 1e-12);  // free fall (body z = world z here)
}

TEST(ContactStage, AbaAndLagrangeGiveTheSameContactForcesAtTheSameState) {
  // A standing human with locked and controlled joints, pushed into the ground, moving,
  // self-collision on: every contact force from the first evaluation of one step.
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(-0.3, 0.3);
  auto base = makeScenario("stand", 1);
  VecX q = base->q(), v = base->v();
  const Model& m = base->model();
  q[2] -= 0.003;  // 3 mm into the ground
  for (int d = 6; d < m.nv; ++d) v[d] = U(rng);
  v.head<6>() << 0.2, -0.1, 0.3, 0.05, 0.02, -0.1;
  std::vector<std::vector<Contact>> got;
  std::vector<int> counts;
  for (int variant = 0; variant < 3; ++variant) {
    auto sim = makeScenario("stand", 1, variant == 1 ? Algorithm::Lagrange : Algorithm::ABA);
    if (variant == 2) sim->setAccelerationSolver(AccelerationSolver::TestForce);
    ContactSettings cs = sim->contactSettings();
    cs.self_collision = true;
    sim->setContactSettings(cs);
    sim->setControl(sim->dofIndex("r_elbow_flexion"), ControlMode::Locked);
    sim->setControl(sim->dofIndex("l_hip_flexion"), ControlMode::Locked);  // partly locked: Lagrange keeps the hip whole
    sim->setControl(sim->dofIndex("l_wrist_flexion"), ControlMode::Free);
    sim->setState(q, v);
    sim->step(1);
    counts.push_back(sim->contactCount());
    got.emplace_back(sim->contacts().begin(), sim->contacts().begin() + sim->contactCount());
  }
  ASSERT_GE(counts[0], 8);
  for (int variant = 1; variant < 3; ++variant) {
    ASSERT_EQ(counts[variant], counts[0]);
    for (int k = 0; k < counts[0]; ++k) {
      const Contact &a = got[0][k], &b = got[variant][k];
      EXPECT_EQ(a.shape, b.shape);
      const double scale = std::max(1.0, a.force().norm());
      EXPECT_LT((a.force() - b.force()).norm() / scale, 1e-9) << variant << " contact " << k;
      EXPECT_LT((a.point - b.point).norm(), 1e-12);
    }
  }
}

TEST(ContactStage, StandingHumanIsCarriedByTheGroundWithCopInsideTheSupportPolygon) {
  auto sim = makeScenario("stand", 1);
  const Model& m = sim->model();
  const double weight = -m.totalMass() * m.gravity.z();
  // The support polygon: the convex hull of the eight foot spheres' lowest points at the start.
  std::vector<Eigen::Vector2d> pts;
  {
    Data d(m);
    forwardKinematics(m, d, sim->q());
    for (const ContactShape& s : sim->contactShapes().shapes)
      if (!s.segments) pts.push_back((bodyPointWorld(d, s.body, s.center) - s.semi_axes.x() * Vec3::UnitZ()).head<2>());
  }
  ASSERT_EQ(pts.size(), 8u);
  const std::vector<Eigen::Vector2d> polygon = hull(pts);
  sim->step(500);  // the landing on the compliant spheres has settled into a slow sway
  double worst_fz = 0.0, worst_inside = HUGE_VAL;
  for (int k = 0; k < 10; ++k) {
    sim->step(50);
    Vec3 F = Vec3::Zero(), cop = Vec3::Zero();
    for (const FootLoad& f : sim->footLoads()) {
      F += f.force;
      cop += f.force.z() * f.cop;
      EXPECT_NEAR(f.force.z() / (0.5 * weight), 1.0, 0.2);  // each foot carries about half
    }
    cop /= F.z();
    worst_fz = std::max(worst_fz, std::abs(F.z() / weight - 1.0));
    worst_inside = std::min(worst_inside, insideBy(polygon, cop.head<2>()));
    for (int c = 0; c < sim->contactCount(); ++c) {
      EXPECT_LT(sim->contacts()[c].depth, 5e-3);  // the deepest sphere under 5 mm
      EXPECT_EQ(sim->contactShapes().shapes[sim->contacts()[c].shape].segments, false);  // only the foot spheres touch
    }
  }
  EXPECT_LT(worst_fz, 1e-2);        // ground reaction = body weight within 1 %
  EXPECT_GT(worst_inside, 0.01);    // the CoP at least 1 cm inside the support polygon
}

// An unloaded foot's centre of pressure is its ground shape's point closest to the ground,
// projected on the plane, at the step's recorded state (its first stage: the state before the
// step), and reading it allocates nothing. Two standing humans lifted 0.3 m and turning, with
// the RK4 and the semi-implicit Euler steps (the contacts inside the solve: their feet's poses
// from pass 1).
TEST(ContactStage, UnloadedFeetGetTheirClosestPointOfTheRecordedState) {
  for (const IntegratorType integ : {IntegratorType::RK4, IntegratorType::SemiImplicitEuler}) {
    auto sim = makeScenario("stand", 2);
    sim->setIntegrator(integ);
    const Model& m = sim->model();
    VecX q = sim->q(), v = VecX::Zero(m.nv);
    for (int h = 0; h < 2; ++h) {
      q[m.idx_q[humanRoots(m)[h]] + 2] += 0.3;
      v[kHumanDofs * h + 0] = 0.8;  // body-frame twist: roll, yaw
      v[kHumanDofs * h + 2] = -0.6;
    }
    sim->setState(q, v);
    sim->step(3);
    const VecX q_recorded = sim->q();  // the next step's first stage
    sim->step(1);
    const Counts c = countAllocations([&] { sim->footLoads(); });
    EXPECT_EQ(c.news + c.mallocs, 0);
    Data d(m);
    forwardKinematics(m, d, q_recorded);
    const Ground& g = sim->ground();
    ASSERT_EQ(sim->footLoads().size(), 4u);
    for (const FootLoad& f : sim->footLoads()) {
      EXPECT_EQ(f.contacts, 0);
      EXPECT_EQ(f.force.norm(), 0.0);
      double best = HUGE_VAL;
      Vec3 cop = Vec3::Zero();
      for (const ContactShape& s : sim->contactShapes().shapes) {
        if (!s.ground || s.body != f.body) continue;
        WorldShape w;
        w.c = bodyPointWorld(d, s.body, s.center);
        w.R = d.X0[s.body].E.transpose() * s.axes;
        w.a = s.semi_axes;
        const ContactGeometry cg = shapeGroundContact(w, g);
        if (-cg.depth < best) best = -cg.depth, cop = cg.point;
      }
      ASSERT_LT(best, HUGE_VAL);
      EXPECT_GT(best, 0.25);  // (lifted)
      cop -= g.distance(cop) * g.normal;
      EXPECT_LT((f.cop - cop).norm(), 1e-12) << "foot " << f.body;
    }
  }
}

TEST(ContactStage, StepWithContactDoesNotAllocate) {
  // Variants 4 and 5: the rigid model (rigid_step.hpp) under ABA and Lagrange.
  for (int variant = 0; variant < 6; ++variant) {
    auto sim = makeScenario("stand", 2, variant == 1 || variant == 5 ? Algorithm::Lagrange : Algorithm::ABA);
    if (variant == 2) sim->setIntegrator(IntegratorType::SemiImplicitEuler);
    if (variant == 3) sim->setAccelerationSolver(AccelerationSolver::TestForce);
    ContactSettings cs = sim->contactSettings();
    if (variant >= 4) cs.model = ContactModel::Rigid;
    cs.self_collision = true;
    cs.body_collision = true;
    sim->setContactSettings(cs);
    sim->setControl(sim->dofIndex("h0/r_knee_flexion"), ControlMode::Locked);
    sim->step(3);  // warm-up: the rebuild after the lock, the first sort of the broad phase
    const Counts c = countAllocations([&] { sim->step(20); });
    EXPECT_EQ(c.news, 0) << variant;
    EXPECT_EQ(c.mallocs, 0) << variant;
    EXPECT_GE(sim->contactCount(), 16);
  }
}


// ---- contact physics under both models (docs/contact.md "Physics tests"). Each body takes the
// ContactModel and states each model's own expectations: the compliant model's smooth friction
// creeps and slides a little further than Coulomb, the rigid model's cone is exact; the rigid
// tolerances are the (sliding 1 %, resting normal force 1e-6, resting penetration
// below 2 x slop = 1 mm). No compliant tolerance is loosened for the rigid runs.

const ContactModel kModels[] = {ContactModel::Compliant, ContactModel::Rigid};

void useModel(Simulator& sim, ContactModel model) {
  ContactSettings cs = sim.contactSettings();
  cs.model = model;
  sim.setContactSettings(cs);
}

/// The largest |f_t| / (mu f_n) of the recorded contacts (mu: the ground's or the segments';
/// HUGE_VAL for a negative normal force): the friction cone holds if it is <= 1 + 1e-9.
double coneRatio(const Simulator& sim) {
  double worst = 0.0;
  for (int k = 0; k < sim.contactCount(); ++k) {
    const Contact& c = sim.contacts()[k];
    const double mu = c.other >= 0 ? sim.contactSettings().friction : sim.ground().friction;
    if (c.normal_force < 0.0) return HUGE_VAL;
    if (c.friction.norm() > 0.0) worst = std::max(worst, c.friction.norm() / (mu * c.normal_force));
  }
  return worst;
}
constexpr double kConeTol = 1.0 + 1e-9;

/// World velocity of the box's origin (free root: v = [w; v] in the body frame).
Vec3 boxVelocity(const Simulator& sim) {
  const Quat r(sim.q()[6], sim.q()[3], sim.q()[4], sim.q()[5]);
  return r.toRotationMatrix() * sim.v().segment<3>(3);
}

/// The resting box settled on the ground, then launched along the ground: the distance to the
/// stop (speed < 1 mm/s at t_stop), the largest cone ratio, and the speed 0.1 s after the stop.
double slideDistance(ContactModel model, double mu, double v0, double& t_stop, double& cone, double& after) {
  double weight = 0.0;
  auto sim = restingBox(2.0, weight);
  useModel(*sim, model);
  Ground g = sim->ground();
  g.friction = mu;
  sim->setGround(g);
  sim->step(1500);  // settled on its corners
  VecX v = sim->v();
  v[3] = v0;  // body x = world x (the box is level)
  const double x0 = sim->q()[0];
  sim->setState(sim->q(), v);
  t_stop = -1.0;
  cone = 0.0;
  for (int k = 0; k < 5000 && t_stop < 0.0; ++k) {
    sim->step(1);
    cone = std::max(cone, coneRatio(*sim));
    if (boxVelocity(*sim).head<2>().norm() < 1e-3) t_stop = sim->time();
  }
  const double x = sim->q()[0] - x0;
  sim->step(100);
  after = boxVelocity(*sim).head<2>().norm();
  return x;
}

TEST(ContactPhysics, SlidingBlockStopsAfterCoulombDistance) {
  // Coulomb: a block launched at v stops after v^2 / (2 mu g). The smooth friction
  // f_t = mu f_n v / sqrt(v^2 + v_s^2) is weaker below the transition velocity v_s, so the block
  // slides further: x = [v sqrt(v^2 + v_s^2) + v_s^2 asinh(v / v_s)] / (2 mu g), which exceeds
  // the Coulomb distance by ~ v_s^2 (ln(2 v / v_s) + 1/2) / v^2 -- 0.3 % at v = 2 m/s, v_s = 0.05 m/s
  // (at v = 0.2 m/s it would be 9 %: the 3 % test needs v >> v_s). "Stopped": speed < 1 mm/s.
  for (ContactModel model : kModels)
    for (double v0 : {1.0, 2.0}) {
      const double mu = 0.5, vs = CompliantParams{}.transition_velocity;
      double t_stop = 0.0, cone = 0.0, after = 0.0;
      const double x = slideDistance(model, mu, v0, t_stop, cone, after);
      const double coulomb = v0 * v0 / (2.0 * mu * kGravity);
      const double smooth = (v0 * std::sqrt(v0 * v0 + vs * vs) + vs * vs * std::asinh(v0 / vs)) / (2.0 * mu * kGravity);
      std::printf("slide %s v0 %.1f: %.5f m in %.3f s; Coulomb %.5f m in %.3f s, smooth friction %.5f m; "
                  "0.1 s later %.2e m/s\n",
                  contactModelName(model), v0, x, t_stop, coulomb, v0 / (mu * kGravity), smooth, after);
      ASSERT_GT(t_stop, 0.0);
      EXPECT_LE(cone, kConeTol);  // |f_t| <= mu f_n at every step
      if (model == ContactModel::Compliant) {
        EXPECT_NEAR(x / coulomb, 1.0, 0.03);
        EXPECT_NEAR(x / smooth, 1.0, 1e-3);  // and the smooth law's own distance (1e-4 seen)
      } else {
        // Rigid: Coulomb's cone exactly (a sliding contact's lambda_t on the cone's edge), so
        // Coulomb's distance and stopping time v / (mu g) within 1 % (the rigid bound),
        // and the semi-implicit step's own distance, x = sum h v_k+1 = v^2 / (2 mu g) - v h / 2
        // (0.5 % and 0.25 % short here), to 1e-3 (1e-5 seen).
        EXPECT_NEAR(x / coulomb, 1.0, 1e-2);
        EXPECT_NEAR(t_stop / (v0 / (mu * kGravity)), 1.0, 1e-2);
        const double h = 1e-3;  // restingBox: the Simulator's default step
        EXPECT_NEAR(x / (coulomb - 0.5 * v0 * h), 1.0, 1e-3);
        EXPECT_LT(after, 1e-9);  // and then it sticks (the smooth law would creep on)
      }
    }
}

/// The box resting on a ground tilted by theta about y (normal (sin, 0, cos): downhill is +x),
/// its bottom parallel to the plane, moving downhill at v0; returns the simulator.
std::unique_ptr<Simulator> boxOnIncline(ContactModel model, double theta, double mu, double v0) {
  double weight = 0.0;
  auto sim = restingBox(2.0, weight);
  useModel(*sim, model);
  Ground g = sim->ground();
  g.normal = Vec3(std::sin(theta), 0.0, std::cos(theta));
  g.friction = mu;
  sim->setGround(g);
  VecX q = sim->q(), v = VecX::Zero(6);
  const Quat r(Eigen::AngleAxisd(theta, Vec3::UnitY()));  // body z = the ground normal
  q.head<3>() = 0.05 * g.normal;                              // the corner spheres touch the plane
  q.segment<4>(3) << r.x(), r.y(), r.z(), r.w();
  v[3] = v0;  // body x: downhill
  sim->setState(q, v);
  return sim;
}

/// Speed along the slope (downhill positive).
double downhillSpeed(const Simulator& sim, double theta) {
  return boxVelocity(sim).dot(Vec3(std::cos(theta), 0.0, -std::sin(theta)));
}

TEST(ContactPhysics, InclineSticksBelowTheFrictionAngleAndSlidesAbove) {
  for (ContactModel model : kModels) {
    const double vs = CompliantParams{}.transition_velocity;
    {
      // tan theta < mu: Coulomb sticks. Smooth friction creeps at the speed where the viscous
      // friction balances the slope: mu v / sqrt(v^2 + v_s^2) = tan theta, i.e.
      // v = v_s r / sqrt(1 - r^2), r = tan theta / mu (0.021 m/s here) -- "sticks" = creeps
      // at that speed, below v_s.
      const double theta = 0.3, mu = 0.8, r = std::tan(theta) / mu;
      auto sim = boxOnIncline(model, theta, mu, 0.0);
      sim->step(1500);
      const Vec3 p0 = sim->q().head<3>();
      double cone = 0.0;
      for (int k = 0; k < 500; ++k) {
        sim->step(1);
        cone = std::max(cone, coneRatio(*sim));
      }
      EXPECT_LE(cone, kConeTol);
      const double creep = downhillSpeed(*sim, theta), predicted = vs * r / std::sqrt(1.0 - r * r);
      const double moved = (sim->q().head<3>() - p0).norm();
      std::printf("incline %s theta %.2f mu %.2f: creeps at %.5f m/s (smooth law: %.5f m/s), %.2e m in 0.5 s\n",
                  contactModelName(model), theta, mu, creep, predicted, moved);
      if (model == ContactModel::Compliant) {
        EXPECT_LT(creep, vs);
        EXPECT_NEAR(creep / predicted, 1.0, 0.02);
      } else {  // Rigid: Coulomb sticks exactly (inside the cone w_t = 0)
        EXPECT_LT(std::abs(creep), 1e-9);
        EXPECT_LT(moved, 1e-6);
      }
    }
    {
      // tan theta > mu: slides with a = g (sin theta - mu cos theta). Started at 0.5 m/s >> v_s so
      // the smooth friction is within mu f_n v_s^2 / (2 v^2) of Coulomb's (0.5 % of it; 1.3 %
      // of a here): 2 %.
      const double theta = 0.6, mu = 0.5;
      auto sim = boxOnIncline(model, theta, mu, 0.5);
      sim->step(200);  // the first contact transient
      const double v1 = downhillSpeed(*sim, theta), t1 = sim->time();
      double cone = 0.0;
      for (int k = 0; k < 500; ++k) {
        sim->step(1);
        cone = std::max(cone, coneRatio(*sim));
      }
      EXPECT_LE(cone, kConeTol);
      const double a = (downhillSpeed(*sim, theta) - v1) / (sim->time() - t1);
      const double predicted = kGravity * (std::sin(theta) - mu * std::cos(theta));
      std::printf("incline %s theta %.2f mu %.2f: a = %.5f m/s^2, Coulomb %.5f\n", contactModelName(model), theta, mu, a,
                  predicted);
      // Rigid: Coulomb's law itself, within the rigid 1 %.
      EXPECT_NEAR(a / predicted, 1.0, model == ContactModel::Compliant ? 0.02 : 1e-2);
    }
  }
}

TEST(ContactPhysics, StandingHumanDoesNotDriftOver60Seconds) {
  // `stand` at 1 kHz for 60 s under semi-implicit Euler (one dynamics evaluation per step, a
  // quarter of RK4's cost: 60 000 steps stay cheap): the ground carries the weight (1 %), no sphere deeper than
  // 5 mm, and the body does not wander: after the first second (settling onto the spheres) the
  // CoM and the pelvis origin stay within 2.5 cm horizontally (the residual sway reaches
  // 17 mm, docs/contact.md; a 1 % tilt of the contact normal, creeping at 0.6 mm/s, reaches
  // 29 mm) and 2 mm vertically of where they were. Under AddressSanitizer 3 s.
  // Both models over 60 s (Release: ~0.5 s compliant, ~2 s rigid CPU; the rigid step of the
  // angle-controlled `stand` builds G by the O(N) articulated route with prescribed DOFs,
  // docs/contact.md "Rigid model"); under AddressSanitizer 3 s and 2 s.
#ifdef __SANITIZE_ADDRESS__
  const int compliant_seconds = 3, rigid_seconds = 2;
#else
  const int compliant_seconds = 60, rigid_seconds = 60;
#endif
  for (ContactModel model : kModels) {
    const int seconds = model == ContactModel::Compliant ? compliant_seconds : rigid_seconds;
    auto sim = makeScenario("stand", 1);
    useModel(*sim, model);
    sim->setIntegrator(IntegratorType::SemiImplicitEuler);
    const Model& m = sim->model();
    const double weight = -m.totalMass() * m.gravity.z();
    sim->step(1000);
    const Vec3 com0 = sim->centerOfMass(), pelvis0 = sim->q().head<3>();
    double worst_fz = 0.0, deepest = 0.0, com_h = 0.0, com_v = 0.0, pel_h = 0.0, pel_v = 0.0;
    bool converged = true;
    int fewest = 1 << 30;
    for (int k = 0; k < 10 * (seconds - 1); ++k) {
      sim->step(100);
      ASSERT_TRUE(sim->q().allFinite());
      converged = converged && sim->rigidSolverStats().converged;
      fewest = std::min(fewest, sim->contactCount());
      double fz = 0.0;
      for (const FootLoad& f : sim->footLoads()) fz += f.force.z();
      worst_fz = std::max(worst_fz, std::abs(fz / weight - 1.0));
      for (int c = 0; c < sim->contactCount(); ++c) deepest = std::max(deepest, sim->contacts()[c].depth);
      const Vec3 dc = sim->centerOfMass() - com0, dp = sim->q().head<3>() - pelvis0;
      com_h = std::max(com_h, dc.head<2>().norm());
      com_v = std::max(com_v, std::abs(dc.z()));
      pel_h = std::max(pel_h, dp.head<2>().norm());
      pel_v = std::max(pel_v, std::abs(dp.z()));
    }
    std::printf("stand %s %d s: |Fz/W - 1| <= %.2e, deepest %.3f mm, CoM moved <= %.4f mm horizontally, %.4f mm "
                "vertically; pelvis %.4f / %.4f mm; at least %d contacts\n",
                contactModelName(model), seconds, worst_fz, 1e3 * deepest, 1e3 * com_h, 1e3 * com_v, 1e3 * pel_h,
                1e3 * pel_v, fewest);
    if (model == ContactModel::Compliant) {
      EXPECT_LT(worst_fz, 1e-2);
      EXPECT_LT(deepest, 5e-3);
      EXPECT_LT(com_h, 0.025);
      EXPECT_LT(com_v, 2e-3);
      EXPECT_LT(pel_h, 0.025);
      EXPECT_LT(pel_v, 2e-3);
    } else {
      // Rigid: no compliance, so no sway: the statue stands still on its contacts. The ground
      // reaction is the weight within the resting 1e-6 (9e-16 seen), the deepest
      // contact below the stated tolerance 2 x slop = 1 mm (0.010 mm seen), and the CoM and
      // pelvis stay within 0.1 mm of where they were at 1 s (< 1 um seen), with at least six
      // foot spheres down and every solve converged.
      EXPECT_LT(worst_fz, 1e-6);
      EXPECT_LT(deepest, 2.0 * sim->contactSettings().rigid.slop);
      EXPECT_LT(com_h, 1e-4);
      EXPECT_LT(com_v, 1e-4);
      EXPECT_LT(pel_h, 1e-4);
      EXPECT_LT(pel_v, 1e-4);
      EXPECT_GE(fewest, 6);
      EXPECT_TRUE(converged);
    }
  }
}

TEST(ContactPhysics, StandingHumanSwitchedFromCompliantToRigidComesToRest) {
  // `stand` under the compliant model, switched to the rigid one mid-sway (after 0.3 s and
  // 0.7 s, as in the page): the statue, 3.8 mm deep on its heels and swaying (kinetic energy
  // 0.21 / 0.07 J), is stopped by the plastic contacts and stands still within 0.2 s
  // (docs/contact.md "Switching models mid-run"). The rigid model keeps the compliant depth it
  // inherits (lifting it out at once raised the body 3.2 mm, +2.37 J, and left it rocking heel to
  // toe for 8 s), also across a rebuild of the reduced model (a lock change 1 s after the switch); so
  // the mechanical energy never rises above its value at the switch by more than 1e-4 J (the
  // projection of the contacts' own drift; it falls by 1.7 / 0.5 mJ here), no contact gets
  // deeper than at the switch, and at the end both feet carry the weight (1 %).
  // Under AddressSanitizer (~30x slower) the 0.3 s switch only, the lock change 0.4 s after it.
#ifdef __SANITIZE_ADDRESS__
  const std::vector<int> switches = {300};
  const int lock_step = 400, steps = 600;
#else
  const std::vector<int> switches = {300, 700};
  const int lock_step = 1000, steps = 1300;
#endif
  for (int switch_steps : switches) {
    auto sim = makeScenario("stand", 1);
    const Model& m = sim->model();
    const double weight = -m.totalMass() * m.gravity.z();
    sim->step(switch_steps);
    useModel(*sim, ContactModel::Rigid);
    const double e0 = sim->kineticEnergy() + sim->potentialEnergy(), ke0 = sim->kineticEnergy();
    double rise = -HUGE_VAL, ke_late = 0.0, deepest = 0.0, deepest0 = 0.0;
    for (int k = 0; k < steps; ++k) {
      // a lock change rebuilds the reduced model (a new rigid solver): it keeps the depths too
      if (k == lock_step) sim->setControl(sim->dofIndex("r_knee_flexion"), ControlMode::Locked);
      sim->step(1);
      if (k == 0)  // the first rigid step's contacts: found at the state of the switch
        for (int c = 0; c < sim->contactCount(); ++c) deepest0 = std::max(deepest0, sim->contacts()[c].depth);
      ASSERT_TRUE(sim->q().allFinite());
      rise = std::max(rise, sim->kineticEnergy() + sim->potentialEnergy() - e0);
      // at rest from 0.2 s on; the step of the rebuild starts its solve cold (1.6e-9 J; 1e-22 in 5 steps)
      if (k >= 200 && k != lock_step) ke_late = std::max(ke_late, sim->kineticEnergy());
      for (int c = 0; c < sim->contactCount(); ++c) deepest = std::max(deepest, sim->contacts()[c].depth);
    }
    double fz = 0.0, fz_min = HUGE_VAL;
    for (const FootLoad& f : sim->footLoads()) {
      fz += f.force.z();
      fz_min = std::min(fz_min, f.force.z());
    }
    std::printf("switched after %d steps (kinetic energy %.4f J, deepest %.3f mm): energy rise <= %.2e J, kinetic "
                "energy from 0.2 s on <= %.2e J, deepest %.3f mm, %d contacts, Fz/W %.6f, lighter foot %.3f W\n",
                switch_steps, ke0, 1e3 * deepest0, rise, ke_late, 1e3 * deepest, sim->contactCount(), fz / weight,
                fz_min / weight);
    EXPECT_GT(ke0, 0.05);  // it was swaying: there is something to stop
    EXPECT_LT(rise, 1e-4);
    EXPECT_LT(ke_late, 1e-9);
    EXPECT_LT(deepest, deepest0 + 1e-6);
    EXPECT_NEAR(fz / weight, 1.0, 1e-2);
    EXPECT_GT(fz_min, 0.2 * weight);  // on both feet
    EXPECT_GE(sim->contactCount(), 6);
    EXPECT_TRUE(sim->rigidSolverStats().converged);
  }
}

/// The rate of change of the total spatial momentum (world, about the origin) at joint
/// accelerations zero and no forces, the velocity-product part of d(A v)/dt = A qdd + (dA/dt) v:
/// per tree, the force its root joint transmits in RNEA without gravity (qdd = 0), in world.
Force momentumBiasRate(const Model& m, Data& d, const VecX& q, const VecX& v) {
  Model weightless = m;
  weightless.gravity.setZero();
  rnea(weightless, d, q, v, VecX::Zero(m.nv));
  Force total = Force::Zero();
  for (int r : humanRoots(m)) total += d.X0[r].applyTransposeForce(d.f[r]);
  return total;
}

/// The rigid step's momentum balance at the step's configuration (TwoHumans... below): after a
/// step from (qk, vk) with CoM ck, h0(qk, v+) - h0(qk, vk) - h (gravity wrench - momentumBiasRate)
/// -- h times the sum of the contact wrenches, zero if they are equal and opposite.
Force rigidStepImbalance(const Simulator& sim, Data& d, const VecX& qk, const VecX& vk, const Vec3& ck) {
  const Model& m = sim.model();
  computeMomentum(m, d, qk, vk);
  const Force ha = d.h0;
  computeMomentum(m, d, qk, sim.v());
  const Vec3 gM = m.totalMass() * m.gravity;
  Force gravity;
  gravity << ck.cross(gM), gM;
  return d.h0 - ha - sim.timeStep() * (gravity - momentumBiasRate(m, d, qk, vk));
}

TEST(ContactPhysics, TwoHumansDroppedOnEachOtherPushEqualAndOpposite) {
  // No ground: the segment contacts between the two humans are internal forces, so the total
  // momentum changes by gravity alone -- P(t) = P0 + M g t and, about the world origin,
  // L(t) = L0 + (c0 t + v0 t^2 / 2) x M g (the CoM is parabolic) -- if and only if every
  // contact pushes both bodies equally and oppositely at the same point. The upper human
  // falls 2 m/s faster and lands across the lower one.
  //
  // The rigid model steps by semi-implicit Euler (its own step), whose velocity-product terms at
  // the old configuration leave P(t), L(t) off by the integrator's error (1.5e-3 here; the
  // compliant model under semi-implicit Euler: 1.6e-3), so the rigid run checks the balance
  // per step instead, where it is exact: v+ = v + h qdd, and at the step's configuration q the
  // identity A(q) qdd = F_ext - (dA/dt) v gives
  //     h0(q, v+) - h0(q, v) = h (gravity wrench - momentumBiasRate(q, v)) + h (sum of contact wrenches),
  // the last term zero if and only if every contact is equal and opposite at one point.
  Data dd(buildScene(std::vector<HumanParams>(2)));
  for (ContactModel model : kModels) {
    auto sim = test::lyingHeap(2, 1, false, IntegratorType::RK4);
    useModel(*sim, model);
    VecX v = sim->v();
    const Model& m = sim->model();
    const int root1 = humanRoots(m)[1];
    const Quat r1(sim->q()[m.idx_q[root1] + 6], sim->q()[m.idx_q[root1] + 3], sim->q()[m.idx_q[root1] + 4],
                  sim->q()[m.idx_q[root1] + 5]);
    v.segment<3>(m.idx_v[root1] + 3) += r1.toRotationMatrix().transpose() * Vec3(0, 0, -2.0);
    sim->setState(sim->q(), v);
    const double M = m.totalMass(), h = sim->timeStep();
    const Vec3 gM = M * m.gravity;
    const Force h0 = sim->momentumWorld();
    const Vec3 c0 = sim->centerOfMass(), v0 = h0.tail<3>() / M;
    double worst_p = 0.0, worst_l = 0.0, max_force = 0.0, cone = 0.0, step_p = 0.0, step_l = 0.0;
    int pair_contacts = 0;
    for (int k = 0; sim->time() < 0.15 - 1e-9; ++k) {
      const VecX qk = sim->q(), vk = sim->v();
      const Vec3 ck = sim->centerOfMass();
      sim->step(1);
      const double t = sim->time();
      const Force hm = sim->momentumWorld();
      const Vec3 P = h0.tail<3>() + gM * t, L = h0.head<3>() + (c0 * t + 0.5 * v0 * t * t).cross(gM);
      worst_p = std::max(worst_p, (hm.tail<3>() - P).norm() / P.norm());
      worst_l = std::max(worst_l, (hm.head<3>() - L).norm() / std::max(1.0, L.norm()));
      cone = std::max(cone, coneRatio(*sim));
      double step_force = 0.0;
      for (int c = 0; c < sim->contactCount(); ++c) {
        const Contact& ct = sim->contacts()[c];
        ASSERT_GE(ct.other, 0);  // no ground
        const bool across = (ct.body < kHumanBodies) != (ct.other < kHumanBodies);
        pair_contacts += across;
        if (across) max_force = std::max(max_force, ct.force().norm());
        step_force = std::max(step_force, ct.force().norm());
      }
      if (model == ContactModel::Rigid && step_force > 0.0) {
        // the per-step balance, relative to the step's largest contact impulse
        const Force e = rigidStepImbalance(*sim, dd, qk, vk, ck);
        const double scale = h * std::max(step_force, M * kGravity);  // (rounding of h0 ~ 300 N s at small forces)
        step_p = std::max(step_p, e.tail<3>().norm() / scale);
        step_l = std::max(step_l, e.head<3>().norm() / scale);
      }
    }
    std::printf("two humans %s: %d contact-steps between them, largest force %.1f N; momentum error %.2e, "
                "angular momentum error %.2e; per step (rigid) %.2e / %.2e of the step's largest impulse (or h M g)\n",
                contactModelName(model), pair_contacts, max_force, worst_p, worst_l, step_p, step_l);
    EXPECT_GT(pair_contacts, 100);
    EXPECT_GT(max_force, 100.0);  // the contacts really carry the landing
    EXPECT_LE(cone, kConeTol);
    if (model == ContactModel::Compliant) {
      // The balance holds to the integration error of the contacts' non-smooth onset (about
      // first order in dt: 2.4e-6 / 1.5e-5 at 0.5 ms); B pushed back 1 % less than A is pushed
      // gives ~5e-4 / 1e-3 (contact_stage.cpp mutation).
      EXPECT_LT(worst_p, 2e-5);
      EXPECT_LT(worst_l, 2e-4);
    } else {
      // Exact per step (rounding: RIGID_STEP_SEEN); B pushed back 1 % less gives ~1e-2.
      EXPECT_LT(step_p, 1e-9);
      EXPECT_LT(step_l, 1e-9);
      // and over the run the semi-implicit Euler's own error (the compliant model's under Euler: 1.6e-3 / RIGID_L_EULER)
      EXPECT_LT(worst_p, 5e-3);
      EXPECT_LT(worst_l, 2e-2);
    }
  }
}

/// What selfContactArm measured.
struct ArmRun {
  double depth = 0.0;       ///< largest overlap of the right forearm / hand with the trunk / pelvis [m], by geometry
  double tau = 0.0;         ///< largest |torque| of the driven r_shoulder_rotation [N m]
  double force = 0.0;       ///< largest contact force [N]
  int contact_steps = 0;    ///< steps with a right-arm--trunk contact
  double momentum = 0.0;    ///< compliant: largest |h0| (started at rest, weightless: stays 0) / the contact impulse so far
  double imbalance = 0.0;   ///< rigid: the largest rigidStepImbalance relative to h max(largest force, 1 N)
};

/// A weightless human (no ground) starting at rest with the right elbow at 90 deg, the forearm
/// pointing forward; the right shoulder's internal rotation follows a smoothstep 0 -> 0.5 rad in
/// 0.5 s (angle control), swinging the forearm into the belly (contact at ~0.2 rad; 19 mm of
/// overlap at 0.5 rad if nothing stops it). The other two shoulder DOFs are held at 0 by
/// angle control, the lumbar and thoracic joints are free (limits on) -- what lets the trunk
/// yield to the contact -- and every other joint is locked. Segment friction 0: with friction the
/// rigid problem jams here (docs/contact.md "Physics tests"). 0.8 s at 1 ms (RK4 / the rigid step).
ArmRun selfContactArm(ContactModel model, bool self_collision) {
  const HumanParams params;
  Simulator sim(buildHuman(params));
  const Model& m = sim.model();
  sim.setGravity(Vec3::Zero());
  const ContactShapes shapes = humanContactShapes(m, {params});
  sim.setContactShapes(shapes);
  ContactSettings cs;
  cs.model = model;
  cs.self_collision = self_collision;
  cs.friction = 0.0;
  sim.setContactSettings(cs);
  VecX q = m.neutral();
  q[m.qIndexOfDof(m.dofIndex("r_elbow_flexion"))] = M_PI / 2;
  sim.setState(q, VecX::Zero(m.nv));
  for (int d = 6; d < m.nv; ++d) {
    const std::string& n = m.dof_names[d];
    if (n.rfind("lumbar_", 0) == 0 || n.rfind("thoracic_", 0) == 0 || n == "r_shoulder_rotation") continue;
    sim.setControl(d, n == "r_shoulder_flexion" || n == "r_shoulder_abduction" ? ControlMode::Angle : ControlMode::Locked);
  }
  const int rot = sim.dofIndex("r_shoulder_rotation");
  sim.setAngleTrajectory(rot, [](double t) {
    const double s = std::min(1.0, t / 0.5);
    return 0.5 * s * s * (3.0 - 2.0 * s);
  });
  std::vector<int> arm, trunk;  // shape indices
  for (int k = 0; k < static_cast<int>(shapes.shapes.size()); ++k) {
    const std::string& n = shapes.shapes[k].name;
    if (n == "r_forearm" || n == "r_hand") arm.push_back(k);
    if (n == "middle_trunk" || n == "pelvis") trunk.push_back(k);
  }
  auto placed = [&](const Data& d, const ContactShape& c) {
    WorldShape w;
    w.c = bodyPointWorld(d, c.body, c.center);
    w.R = bodyRotationWorld(d, c.body) * c.axes;
    w.a = c.semi_axes;
    return w;
  };
  auto isArm = [&](int body) { return m.body_names[body] == "r_forearm" || m.body_names[body] == "r_hand"; };
  Data d(m);
  ArmRun out;
  double impulse = 0.0;
  for (int k = 0; k < 800; ++k) {
    const VecX qk = sim.q(), vk = sim.v();
    const Vec3 ck = sim.centerOfMass();
    sim.step(1);
    double step_force = 0.0;
    bool arm_contact = false;
    for (int c = 0; c < sim.contactCount(); ++c) {
      const Contact& ct = sim.contacts()[c];
      step_force = std::max(step_force, ct.force().norm());
      impulse += ct.force().norm() * sim.timeStep();
      arm_contact = arm_contact || (ct.other >= 0 && (isArm(ct.body) || isArm(ct.other)));
    }
    out.contact_steps += arm_contact;
    out.force = std::max(out.force, step_force);
    out.tau = std::max(out.tau, std::abs(sim.jointTorques()[rot]));
    if (model == ContactModel::Compliant) {
      if (impulse > 0.0) out.momentum = std::max(out.momentum, sim.momentumWorld().norm() / impulse);
    } else if (step_force > 0.0) {
      const Force e = rigidStepImbalance(sim, d, qk, vk, ck);
      out.imbalance = std::max(out.imbalance, e.norm() / (sim.timeStep() * std::max(step_force, 1.0)));
    }
    forwardKinematics(m, d, sim.q());
    for (int a : arm)
      for (int b : trunk) {
        ContactGeometry g;
        if (shapeShapeContact(placed(d, shapes.shapes[a]), placed(d, shapes.shapes[b]), 0.0, g))
          out.depth = std::max(out.depth, g.depth);
      }
  }
  return out;
}

TEST(ContactPhysics, SelfContactStopsTheForearmAtTheBelly) {
  // The right forearm driven into the belly (selfContactArm). With self-collision on, the contact
  // stops it at the surface -- the overlap stays below the model's penetration (compliant: 5 mm,
  // the foot spheres' bound; rigid: 2 x slop) -- the contacts are equal and opposite (the weightless
  // body at rest keeps zero momentum: compliant, relative to the contact impulse; rigid, per step
  // exactly, rigidStepImbalance), and the driven joint's torque rises (> 5 x the torque of the
  // same motion through nothing). With self-collision off the forearm passes into the trunk
  // (> 15 mm overlap) with no contact.
  for (ContactModel model : kModels) {
    const ArmRun on = selfContactArm(model, true), off = selfContactArm(model, false);
    std::printf("self-contact %s: on: overlap %.2f mm, shoulder rotation torque <= %.2f N m, force <= %.1f N, %d "
                "contact steps, momentum %.2e of the impulse (compliant), step imbalance %.2e (rigid); off: overlap "
                "%.2f mm, torque <= %.3f N m, %d contact steps\n",
                contactModelName(model), 1e3 * on.depth, on.tau, on.force, on.contact_steps, on.momentum, on.imbalance,
                1e3 * off.depth, off.tau, off.contact_steps);
    EXPECT_EQ(off.contact_steps, 0);
    EXPECT_GT(off.depth, 0.015);  // passes through
    EXPECT_GT(on.contact_steps, 20);
    EXPECT_LT(on.depth, model == ContactModel::Compliant ? 5e-3 : 2.0 * ContactSettings().rigid.slop);
    EXPECT_GT(on.tau, 5.0 * off.tau);
    if (model == ContactModel::Compliant)
      EXPECT_LT(on.momentum, 1e-4);  // 1e-5 seen (RK4)
    else
      EXPECT_LT(on.imbalance, 1e-9);
  }
}

TEST(ContactPhysics, HundredHumansDroppedInAHeap) {
  // 100 humans in four crossed layers of 25 fall onto the ground and onto each other with body
  // collision on (lyingHeap: 0.5 ms semi-implicit Euler), 300 steps (0.15 s: the bottom layer
  // lands, the layers above land on it). No NaN, no blow-up (kinetic + potential energy never above its start:
  // the contacts only store and dissipate), no shape deeper than 3 cm in the ground, and no
  // allocation after the first step. Under AddressSanitizer 12 humans (three layers of 4).
  //
  // The rigid run takes the same 100 humans (4 humans in two layers of 2 under AddressSanitizer):
  // G and PGS per contact island (islands.hpp; up to 251 contacts, the largest island 37), 0.92 s
  // CPU for the 300 steps (8.1 s with one dense block for the scene; 25 humans: 0.16 s, 0.41 s
  // before). The limit pivots flip one violator per human at once: up to 6 solves a step (71
  // with one violator of the whole scene a solve).
  // Its contacts are recorded at the depth they were found at, before the step lifts them:
  // at most the slop plus h |v_n| for a contact that opened in the step -- below 2 x slop + h 2 m/s
  // = 2 mm (1.29 mm seen).
#ifdef __SANITIZE_ADDRESS__
  const int compliant_humans = 12, compliant_per_layer = 4, rigid_humans = 4, rigid_per_layer = 2;
#else
  const int compliant_humans = 100, compliant_per_layer = 25, rigid_humans = 100, rigid_per_layer = 25;
#endif
  for (ContactModel model : kModels) {
    const bool rigid = model == ContactModel::Rigid;
    const int humans = rigid ? rigid_humans : compliant_humans, per_layer = rigid ? rigid_per_layer : compliant_per_layer;
    auto sim = test::lyingHeap(humans, per_layer, true, IntegratorType::SemiImplicitEuler);  // 1 evaluation per step
    useModel(*sim, model);
    const double e0 = sim->kineticEnergy() + sim->potentialEnergy();
    sim->step(1);  // builds the pair filter (body collision on): allocates
    double e_max = -HUGE_VAL, deepest = 0.0, cone = 0.0;
    long overflow = 0;
    int most = 0, across = 0, solves = 0;
    const Counts c = countAllocations([&] {
      for (int k = 0; k < 299; ++k) {
        sim->step(1);
        e_max = std::max(e_max, sim->kineticEnergy() + sim->potentialEnergy());
        overflow = std::max(overflow, sim->contactOverflow());
        most = std::max(most, sim->contactCount());
        solves = std::max(solves, sim->dynamicsSolves());
        cone = std::max(cone, coneRatio(*sim));
        for (int i = 0; i < sim->contactCount(); ++i) {
          const Contact& ct = sim->contacts()[i];
          if (ct.other < 0) deepest = std::max(deepest, ct.depth);
          else across += ct.body / kHumanBodies != ct.other / kHumanBodies;
        }
      }
    });
    std::printf("heap %s of %d: up to %d contacts (room for %d), overflow %ld, %d contact-steps between humans; "
                "deepest in the ground %.2f mm; energy max %.1f J vs start %.1f J; up to %d dynamics solves a step\n",
                contactModelName(model), humans, most, sim->maxContacts(), overflow, across, 1e3 * deepest, e_max, e0,
                solves);
    EXPECT_TRUE(sim->q().allFinite());
    EXPECT_TRUE(sim->v().allFinite());
    EXPECT_LE(e_max, e0 + 1e-6 * std::abs(e0));
    EXPECT_LT(deepest, rigid ? 2.0 * sim->contactSettings().rigid.slop + sim->timeStep() * 2.0 : 0.03);
    EXPECT_GT(across, 0);  // the humans do land on each other
    EXPECT_LE(cone, kConeTol);
    EXPECT_EQ(c.news, 0);
    EXPECT_EQ(c.mallocs, 0);
  }
}

}  // namespace

TEST(ContactStage, FootLoadsOfManyHumansAreEachFootsOwnContacts) {
  // Three humans standing, one lifted clear: every foot's load is the sum over the contacts on
  // that foot's body (taken here from contacts()), its centre of pressure their f_n-weighted
  // mean; the lifted human's feet carry nothing and report the point closest to the ground.
  auto sim = makeScenario("stand", 3);
  VecX q = sim->q();
  const int root2 = sim->model().idx_q[sim->model().bodyIndex("h2/pelvis")];
  q[root2 + 2] += 0.5;  // h2 0.5 m up
  sim->setState(q, sim->v());
  sim->step(20);
  const std::vector<FootLoad>& feet = sim->footLoads();
  ASSERT_EQ(feet.size(), 6u);
  int loaded = 0;
  for (const FootLoad& f : feet) {
    Vec3 force = Vec3::Zero(), moment = Vec3::Zero();
    double fn = 0.0;
    int n = 0;
    for (int k = 0; k < sim->contactCount(); ++k) {
      const Contact& c = sim->contacts()[k];
      if (c.other >= 0 || c.body != f.body) continue;
      force += c.force();
      moment += c.normal_force * c.point;
      fn += c.normal_force;
      ++n;
    }
    const std::string name = sim->model().body_names[f.body];
    EXPECT_EQ(f.contacts, n) << name;
    EXPECT_LT((f.force - force).norm(), 1e-12 * (1.0 + force.norm())) << name;
    if (fn > 0.0) {
      ++loaded;
      EXPECT_LT((f.cop.head<2>() - (moment / fn).head<2>()).norm(), 1e-12) << name;
      EXPECT_EQ(name.rfind("h2/", 0), std::string::npos) << "the lifted human's foot " << name << " is loaded";
    } else {
      EXPECT_EQ(name.rfind("h2/", 0), 0u) << name << " carries nothing";
      // its own foot's point: below that foot's origin, not another foot's
      Data d(sim->model());
      forwardKinematics(sim->model(), d, sim->q());
      EXPECT_LT((f.cop.head<2>() - d.X0[f.body].r.head<2>()).norm(), 0.15) << name;
    }
    EXPECT_NEAR(sim->ground().distance(f.cop), 0.0, 1e-12) << name;
  }
  EXPECT_EQ(loaded, 4);
}
