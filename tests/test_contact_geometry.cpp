// Contact geometry (core/contact/{ground,shapes,collision,broad_phase,pair_filter,contact_settings}):
// exact shape-ground depths, ellipsoid-ellipsoid against brute force, the broad phase against
// all pairs, the human's foot spheres and the neutral pose without self-contact, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "core/algorithms/kinematics.hpp"
#include "core/algorithms/momentum.hpp"
#include "core/contact/broad_phase.hpp"
#include "core/contact/collision.hpp"
#include "core/contact/contact_settings.hpp"
#include "core/contact/ground.hpp"
#include "core/contact/pair_filter.hpp"
#include "core/contact/shapes.hpp"
#include "core/human/human.hpp"
#include "core/multibody/data.hpp"

using namespace anthrodyn;

namespace {

Mat3 gaussianRotation(std::mt19937& rng) {
  std::normal_distribution<double> N;
  return Eigen::Quaterniond(N(rng), N(rng), N(rng), N(rng)).normalized().toRotationMatrix();
}

WorldShape randomEllipsoid(std::mt19937& rng, const Vec3& c) {
  std::uniform_real_distribution<double> U(0.04, 0.15);
  WorldShape s;
  s.c = c;
  s.R = gaussianRotation(rng);
  s.a = Vec3(U(rng), U(rng), U(rng));
  return s;
}

/// Points on the surface of s: a latitude/longitude grid of the unit sphere mapped through
/// the ellipsoid (x = c + R diag(a) u).
std::vector<Vec3> surfaceSamples(const WorldShape& s, int n_lat, int n_lon) {
  std::vector<Vec3> out;
  for (int i = 0; i <= n_lat; ++i) {
    const double th = M_PI * i / n_lat;
    for (int j = 0; j < n_lon; ++j) {
      const double ph = 2.0 * M_PI * j / n_lon;
      const Vec3 u(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      out.push_back(s.c + s.R * s.a.cwiseProduct(u));
    }
  }
  return out;
}

/// |diag(1/a) R^T (p - c)|: 1 on the surface.
double surfaceLevel(const WorldShape& s, const Vec3& p) {
  return (s.R.transpose() * (p - s.c)).cwiseQuotient(s.a).norm();
}

}  // namespace

TEST(ContactGeometry, SpherePlaneDepthIsExact) {
  Ground g;
  g.height = 0.3;
  WorldShape s;
  s.c = Vec3(0.2, -0.1, 0.35);
  s.a = Vec3::Constant(0.1);
  const ContactGeometry c = shapeGroundContact(s, checkedGround(g));
  EXPECT_NEAR(c.depth, 0.05, 1e-15);
  EXPECT_NEAR((c.normal - Vec3::UnitZ()).norm(), 0.0, 1e-15);
  // Midway between the deepest point (z = 0.25) and the plane (z = 0.3).
  EXPECT_NEAR((c.point - Vec3(0.2, -0.1, 0.275)).norm(), 0.0, 1e-15);
  s.c.z() = 0.45;  // 5 cm above
  EXPECT_NEAR(shapeGroundContact(s, checkedGround(g)).depth, -0.05, 1e-15);
}

TEST(ContactGeometry, EllipsoidPlaneDepthMatchesSampledSurface) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    Ground g;
    g.normal = Vec3(0.3, -0.2, 1.0);
    g.height = 0.05;
    g = checkedGround(g);
    const WorldShape s = randomEllipsoid(rng, Vec3(0.1, 0.2, 0.08));
    const ContactGeometry c = shapeGroundContact(s, g);
    double deepest = -HUGE_VAL;  // max over samples of -distance
    for (const Vec3& p : surfaceSamples(s, 200, 400)) deepest = std::max(deepest, -g.distance(p));
    // The samples cannot go deeper than the exact depth, and come within the grid's reach:
    // a grid step of pi/200 misses the deepest point by at most a_max (pi/200)^2 / 2.
    EXPECT_GE(c.depth, deepest - 1e-12);
    EXPECT_NEAR(c.depth, deepest, 1.3e-4 * s.a.maxCoeff()) << trial;
    // The reported point is half-way between the surface point and the plane.
    const Vec3 surface = c.point - 0.5 * c.depth * g.normal;
    EXPECT_NEAR(surfaceLevel(s, surface), 1.0, 1e-12);
    EXPECT_NEAR(g.distance(surface), -c.depth, 1e-12);
  }
}

TEST(ContactGeometry, EllipsoidEllipsoidGapMatchesBruteForceDistance) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    const WorldShape A = randomEllipsoid(rng, Vec3::Zero());
    std::normal_distribution<double> N;
    const Vec3 dir = Vec3(N(rng), N(rng), N(rng)).normalized();
    const WorldShape B = randomEllipsoid(rng, (A.a.maxCoeff() + 0.17) * dir);
    // Brute force: the closest pair of surface samples.
    const std::vector<Vec3> pa = surfaceSamples(A, 50, 100), pb = surfaceSamples(B, 50, 100);
    // (Plain doubles: 25 million pairs a trial, and test code is built at -O0.)
    std::vector<double> xb(3 * pb.size());
    for (std::size_t j = 0; j < pb.size(); ++j) xb[3 * j] = pb[j].x(), xb[3 * j + 1] = pb[j].y(), xb[3 * j + 2] = pb[j].z();
    double d2 = HUGE_VAL;
    for (const Vec3& x : pa) {
      const double x0 = x.x(), x1 = x.y(), x2 = x.z();
      const double* y = xb.data();
      for (std::size_t j = 0; j < pb.size(); ++j, y += 3) {
        const double e0 = x0 - y[0], e1 = x1 - y[1], e2 = x2 - y[2];
        const double q = e0 * e0 + e1 * e1 + e2 * e2;
        if (q < d2) d2 = q;
      }
    }
    const double brute = std::sqrt(d2);
    ContactGeometry c;
    ASSERT_TRUE(shapeShapeContact(A, B, 1.0, c)) << trial;  // within the 1 m margin
    ASSERT_LT(c.depth, 0.0) << trial;
    // Sampled pairs are never closer than the surfaces, and 50 x 100 samples come within
    // 0.5 mm (seen: 0.12 mm at most).
    EXPECT_LE(-c.depth, brute + 1e-12) << trial;
    EXPECT_NEAR(-c.depth, brute, 5e-4) << trial;
    // Apart beyond a small margin: no contact.
    ContactGeometry unused;
    EXPECT_FALSE(shapeShapeContact(A, B, 0.5 * brute, unused)) << trial;
  }
}

TEST(ContactGeometry, EllipsoidEllipsoidDepthSeparatesTheShapes) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const WorldShape A = randomEllipsoid(rng, Vec3::Zero());
    std::normal_distribution<double> N;
    const Vec3 dir = Vec3(N(rng), N(rng), N(rng)).normalized();
    WorldShape B = randomEllipsoid(rng, 0.06 * dir);  // overlapping
    ContactGeometry c;
    ASSERT_TRUE(shapeShapeContact(A, B, 0.0, c)) << trial;
    ASSERT_GT(c.depth, 0.0) << trial;
    EXPECT_NEAR(c.normal.norm(), 1.0, 1e-12);
    // Moving B out along -normal (the normal points from B into A) by the depth leaves them
    // touching: then no overlap along any of many sampled directions beyond rounding, and
    // a sampled direction reaches the remaining gap of ~0.
    B.c -= c.depth * c.normal;
    const Mat3 QA = A.Q(), QB = B.Q();
    double fmin = HUGE_VAL;
    for (int k = 0; k < 20000; ++k) {
      const Vec3 n = Vec3(N(rng), N(rng), N(rng)).normalized();
      fmin = std::min(fmin, n.dot(A.c - B.c) + std::sqrt(n.dot(QA * n)) + std::sqrt(n.dot(QB * n)));
    }
    EXPECT_GE(fmin, -1e-12) << trial;  // the found direction was the global minimum: none separates more
    // 20000 directions are ~0.025 rad apart: f, curved by ~h_A + h_B, is missed by ~0.3 mm at most.
    EXPECT_LT(fmin, 2e-3 * (A.a.maxCoeff() + B.a.maxCoeff())) << trial;
  }
}

TEST(ContactGeometry, SweepAndPruneFindsExactlyTheOverlappingPairs) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> P(0.0, 2.0), S(0.01, 0.3);
  const int n = 300;
  std::vector<Aabb> boxes(n);
  SweepAndPrune sap(n, n * n);
  for (int round = 0; round < 3; ++round) {  // reuse: the persistent order starts unsorted, then nearly sorted
    for (Aabb& b : boxes) {
      const Vec3 c(P(rng), P(rng), P(rng)), e(S(rng), S(rng), S(rng));
      b.lo = c - e;
      b.hi = c + e;
    }
    auto allowed = [](int i, int j) { return (i + j) % 7 != 0; };
    const int count = sap.update(boxes, n, allowed);
    std::set<std::pair<int, int>> got(sap.pairs().begin(), sap.pairs().begin() + count), want;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const Aabb &a = boxes[i], &b = boxes[j];
        if ((a.lo.array() <= b.hi.array()).all() && (b.lo.array() <= a.hi.array()).all() && allowed(i, j))
          want.insert({i, j});
      }
    EXPECT_EQ(static_cast<size_t>(count), got.size());  // no pair twice
    EXPECT_EQ(got, want) << round;
    EXPECT_GT(want.size(), 100u);
    EXPECT_EQ(sap.overflow(), 0);
  }
  SweepAndPrune small(n, 10);  // overflow is counted, not written
  const int count = small.update(boxes, n, [](int, int) { return true; });
  EXPECT_EQ(count, 10);
  EXPECT_GT(small.overflow(), 0);
}

TEST(ContactGeometry, FootSpheresRestOnTheSoleInsideTheFoot) {
  const HumanParams p;
  const Model m = buildHuman(p);
  const ContactShapes shapes = humanContactShapes(m, {p});
  checkContactShapes(m, shapes);
  Data d(m);
  forwardKinematics(m, d, m.neutral());
  Ground g;
  g = checkedGround(g);
  int spheres = 0;
  for (const ContactShape& s : shapes.shapes) {
    if (s.segments) continue;  // the foot spheres: ground only
    ++spheres;
    WorldShape w;
    w.c = bodyPointWorld(d, s.body, s.center);
    w.a = s.semi_axes;
    // Every sphere touches the ground plane in the standing pose (the soles are at z = 0).
    EXPECT_NEAR(shapeGroundContact(w, g).depth, 0.0, 1e-12) << s.name;
  }
  EXPECT_EQ(spheres, 8);
  ASSERT_EQ(shapes.feet.size(), 2u);
  // The spheres span the foot's length and breadth (0.152 H and 0.055 H).
  const auto fs = footContactPoints(p, false);
  const double H = p.height;
  EXPECT_NEAR(fs[3].center.x() + fs[3].radius - (fs[0].center.x() - fs[0].radius),
              humanAnthropometry(p).segments[static_cast<int>(Segment::RFoot)].length, 1e-12);
  EXPECT_NEAR(std::abs(fs[1].center.y() - fs[2].center.y()) + 2 * fs[1].radius, 0.055 * H, 2e-3 * H);
  // The right foot's medial ball is on the left (+y), the left foot's on the right.
  EXPECT_GT(fs[1].center.y(), fs[2].center.y());
  const auto fl = footContactPoints(p, true);
  EXPECT_LT(fl[1].center.y(), fl[2].center.y());
  // The standing CoM projects inside the support polygon of the eight spheres' contact points.
  computeCenterOfMass(m, d, m.neutral(), VecX::Zero(m.nv));
  double xmin = HUGE_VAL, xmax = -HUGE_VAL, ymin = HUGE_VAL, ymax = -HUGE_VAL;
  for (const ContactShape& s : shapes.shapes)
    if (!s.segments) {
      const Vec3 w = bodyPointWorld(d, s.body, s.center);
      xmin = std::min(xmin, w.x()), xmax = std::max(xmax, w.x());
      ymin = std::min(ymin, w.y()), ymax = std::max(ymax, w.y());
    }
  EXPECT_GT(d.com.x(), xmin);
  EXPECT_LT(d.com.x(), xmax);
  EXPECT_GT(d.com.y(), ymin);
  EXPECT_LT(d.com.y(), ymax);
}

TEST(ContactGeometry, NeutralStandingPoseHasNoSelfContact) {
  const std::vector<HumanParams> hs(2);
  const Model m = buildScene(hs);
  const ContactShapes shapes = humanContactShapes(m, hs);
  const PairFilter filter(m, shapes);
  Data d(m);
  forwardKinematics(m, d, m.neutral());
  auto world = [&](const ContactShape& s) {
    WorldShape w;
    w.c = bodyPointWorld(d, s.body, s.center);
    w.R = bodyRotationWorld(d, s.body) * s.axes;
    w.a = s.semi_axes;
    return w;
  };
  int allowed = 0, overlapping_drawn = 0;
  for (size_t i = 0; i < shapes.shapes.size(); ++i)
    for (size_t j = i + 1; j < shapes.shapes.size(); ++j) {
      const ContactShape &a = shapes.shapes[i], &b = shapes.shapes[j];
      if (!a.segments || !b.segments || a.body == b.body) continue;
      ContactGeometry c;
      const bool touch = shapeShapeContact(world(a), world(b), 0.0, c) && c.depth > 0.0;
      if (touch) ++overlapping_drawn;
      if (!filter.allowed(a.body, b.body, true, true)) continue;
      ++allowed;
      EXPECT_FALSE(touch) << a.name << " - " << b.name << " overlap by " << c.depth;
    }
  // The drawn ellipsoids do overlap in the neutral pose (beyond parent-child pairs), and the
  // filter leaves most non-adjacent pairs in: both feet, both hands, arm - leg.
  EXPECT_GT(overlapping_drawn, 0);
  EXPECT_GT(allowed, 150);
  EXPECT_FALSE(filter.neutralOverlaps().empty());
  const std::vector<int> roots = humanRoots(m);
  const int rf = roots[0] + static_cast<int>(Segment::RFoot), lf = roots[0] + static_cast<int>(Segment::LFoot);
  EXPECT_TRUE(filter.allowed(rf, lf, true, false));
  EXPECT_FALSE(filter.allowed(rf, lf, false, true));  // self-collision off
  EXPECT_TRUE(filter.allowed(rf, roots[1] + static_cast<int>(Segment::RFoot), false, true));  // another human
  EXPECT_FALSE(filter.allowed(rf, roots[0] + static_cast<int>(Segment::RShank), true, true));  // adjacent
}

TEST(ContactGeometry, BadInputNamesTheField) {
  auto message = [](auto f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  Ground g;
  g.friction = -0.1;
  EXPECT_NE(message([&] { checkedGround(g); }).find("friction coefficient mu"), std::string::npos);
  g = Ground();
  g.restitution = 1.5;
  EXPECT_NE(message([&] { checkedGround(g); }).find("restitution e"), std::string::npos);
  g = Ground();
  g.normal = Vec3::Zero();
  EXPECT_NE(message([&] { checkedGround(g); }).find("non-zero length"), std::string::npos);
  g = Ground();
  g.height = NAN;
  EXPECT_NE(message([&] { checkedGround(g); }).find("ground height"), std::string::npos);
  ContactSettings s;
  s.compliant.stiffness = 0.0;
  EXPECT_NE(message([&] { checkContactSettings(s); }).find("contact stiffness k"), std::string::npos);
  s = ContactSettings();
  s.compliant.stiffness = INFINITY;
  EXPECT_NE(message([&] { checkContactSettings(s); }).find("contact stiffness k"), std::string::npos);
  s = ContactSettings();
  s.compliant.dissipation = -1.0;
  EXPECT_NE(message([&] { checkContactSettings(s); }).find("dissipation"), std::string::npos);
  s = ContactSettings();
  s.compliant.transition_velocity = 0.0;
  EXPECT_NE(message([&] { checkContactSettings(s); }).find("transition velocity"), std::string::npos);
  s = ContactSettings();
  s.friction = -1.0;
  EXPECT_NE(message([&] { checkContactSettings(s); }).find("segment friction"), std::string::npos);
  EXPECT_EQ(message([&] { checkContactSettings(ContactSettings()); }), "no throw");
  EXPECT_NE(message([&] { contactModelFromName("soft"); }).find("compliant or rigid"), std::string::npos);
  const Model m = buildHuman(HumanParams());
  ContactShapes shapes = visualContactShapes(m);
  shapes.shapes[0].semi_axes.x() = 0.0;
  EXPECT_NE(message([&] { checkContactShapes(m, shapes); }).find("semi-axes"), std::string::npos);
  shapes = visualContactShapes(m);
  shapes.shapes[0].body = 99;
  EXPECT_NE(message([&] { checkContactShapes(m, shapes); }).find("body = 99"), std::string::npos);
}

TEST(ContactSettings, ModelNamesRoundTrip) {
  // The list the browser's model choice is built from: every name parses to the model of that name.
  const std::vector<std::string>& names = contactModelNames();
  ASSERT_FALSE(names.empty());
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(contactModelName(contactModelFromName(names[i])), names[i]);
    EXPECT_EQ(static_cast<size_t>(contactModelFromName(names[i])), i) << names[i] << ": enum order";
  }
}
