// Ground culling (core/contact/ground_cull.*, ContactStage::kinematics): the bodies and shapes
// it skips are exactly ones without ground contact, so the culled stage gives the unculled
// stage's contacts and forces bit for bit.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <random>

#include "core/algorithms/kinematics.hpp"
#include "core/contact/collision.hpp"
#include "core/contact/contact_stage.hpp"
#include "core/contact/ground_cull.hpp"
#include "core/human/human.hpp"
#include "core/multibody/reduce.hpp"
#include "tests/ground_spheres.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;

namespace {

/// A random configuration of the human near the ground: pelvis at a random height in
/// [-0.1, 1.1] m (its standing height is 0.94 m) with a random orientation, every joint angle
/// in [-1.2, 1.2] rad.
VecX randomPose(const Model& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> gauss;
  VecX q = m.neutral();
  for (int b = 0; b < m.nbodies(); ++b) {
    const Joint& J = m.joints[b];
    double* qb = q.data() + m.idx_q[b];
    if (J.type == JointType::Free) {
      qb[0] = 0.3 * u(rng);
      qb[1] = 0.3 * u(rng);
      qb[2] = 0.5 + 0.6 * u(rng) - m.Xtree[b].r.z();  // q is the offset from Xtree
      Eigen::Vector4d quat(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
      quat.normalize();
      for (int k = 0; k < 4; ++k) qb[3 + k] = quat[k];
    } else {
      for (int k = 0; k < J.nq; ++k) qb[k] = 1.2 * u(rng);
    }
  }
  return q;
}

/// A ground tilted up to ~0.2 rad, height in [-0.1, 0.1] m.
Ground randomGround(std::mt19937& rng) { return test::randomGround(rng, 0.2, 0.1); }

bool same(const Vec3& a, const Vec3& b) { return (a.array() == b.array()).all(); }

struct Human {
  Model full = buildHuman(HumanParams{});
  ContactShapes shapes = humanContactShapes(full, {HumanParams{}});
};

}  // namespace

// Bodies skipped by GroundCull::kinematics carry (with their subtrees) only ground shapes
// whose exact ground test gives no contact; the computed bodies' poses and velocities are
// those of the same kinematics of every body (kinematicsAll) bit for bit (that one equals the
// body-frame forwardKinematics to rounding: Kinematics.WorldPoseVelocityStepMatchesTheBodyFrameRecursion).
// The poses come close: some skipped
// body's nearest shape is within 1 cm of the ground.
TEST(ContactCull, SkippedBodiesHaveNoGroundContact) {
  const Human h;
  std::mt19937 rng(7);
  for (const bool locks : {false, true}) {
    std::vector<char> locked(h.full.nv, 0);
    if (locks)  // knees, elbows and the right wrist welded: shapes on merged bodies, rotated Xtree
      for (int d = 0; d < h.full.nv; ++d) {
        const std::string& n = h.full.dof_names[d];
        if (n.find("knee") != std::string::npos || n.find("elbow") != std::string::npos ||
            n.rfind("r_wrist", 0) == 0)
          locked[d] = 1;
      }
    const ReducedModel r = reduceModel(h.full, locked, randomPose(h.full, rng), true);
    const Model& m = r.model;
    std::vector<int> body;
    std::vector<Vec3> centre;
    std::vector<double> radius;
    std::vector<WorldShape> local;  // the ground shapes on the reduced bodies
    for (const ContactShape& s : h.shapes.shapes) {
      if (!s.ground) continue;
      const Transform& X = r.X_body[s.body];
      body.push_back(r.body[s.body]);
      centre.push_back(X.pointInverse(s.center));
      radius.push_back(s.semi_axes.maxCoeff());
      WorldShape w;
      w.c = centre.back();
      w.R = X.E.transpose() * s.axes;
      w.a = s.semi_axes;
      local.push_back(w);
    }
    GroundCull cull(m, body, centre, radius, {}), every(m, body, centre, radius, {});
    Data culled(m), all(m), full(m);
    int skipped = 0, poses_with_contact_and_skip = 0;
    double nearest_skipped_gap = HUGE_VAL;
    for (int trial = 0; trial < 6000; ++trial) {
      VecX q = randomPose(h.full, rng), qr(m.nq), vr(m.nv);
      gatherState(r, q, test::randomVector(rng, h.full.nv), qr, vr);
      const Ground g = randomGround(rng);
      cull.kinematics(m, culled, qr, vr, g, false);
      every.kinematicsAll(m, all, qr, vr);
      forwardKinematics(m, full, qr, vr);
      bool contact = false, skip = false;
      for (size_t k = 0; k < body.size(); ++k) {
        const int b = body[k];
        WorldShape w = local[k];
        w.c = full.X0[b].pointInverse(local[k].c);
        w.R = full.X0[b].E.transpose() * local[k].R;
        const double depth = shapeGroundContact(w, g).depth;
        if (depth > 0.0) contact = true;
        // a skipped body: none of its ancestors or itself computed
        if (!cull.reached(b)) {
          EXPECT_FALSE(depth > 0.0) << "trial " << trial << " shape " << k << " depth " << depth;
          nearest_skipped_gap = std::min(nearest_skipped_gap, -depth);
        }
      }
      for (int b = 0; b < m.nbodies(); ++b) {
        if (!cull.reached(b)) {
          ++skipped;
          skip = true;
          continue;
        }
        ASSERT_TRUE(same(culled.X0[b].r, all.X0[b].r) && (culled.X0[b].E.array() == all.X0[b].E.array()).all());
        const WorldMotion &wc = cull.world(b), &wa = every.world(b);
        ASSERT_TRUE(same(wc.w, wa.w) && same(wc.u, wa.u) && same(wc.r, wa.r) && (wc.R.array() == wa.R.array()).all());
      }
      if (contact && skip) ++poses_with_contact_and_skip;
    }
    EXPECT_GT(skipped, 10000) << "locks " << locks;
    EXPECT_GT(poses_with_contact_and_skip, 2000) << "locks " << locks;
    EXPECT_LT(nearest_skipped_gap, 0.01) << "locks " << locks;
  }
}

// The culled stage (ContactStage::kinematics with all = false) on random poses, velocities and
// grounds, recording and not, against
//  * the exact ground test of every ground shape at the full forward kinematics (no bound at
//    all): the same contacts (shape, depth) and each unloaded foot's closest point, and
//  * the stage with every body's kinematics (all = true): the same contacts (point, normal,
//    depth, forces), foot loads and external forces, bit for bit.
TEST(ContactCull, CulledStageGivesTheUnculledContactsAndForces) {
  const Human h;
  std::mt19937 rng(11);
  const ReducedModel r = reduceModel(h.full, std::vector<char>(h.full.nv, 0), h.full.neutral(), true);
  ContactStage culled(h.full, r, h.shapes, nullptr), unculled(h.full, r, h.shapes, nullptr);
  const ContactSettings s;
  Data dc(r.model), du(r.model), d(r.model);
  ExternalForces fc(r.model.nbodies()), fu(r.model.nbodies());
  int contacts = 0, unloaded_feet = 0, ellipsoid_contacts = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const VecX q = randomPose(h.full, rng), v = test::randomVector(rng, h.full.nv);
    const Ground g = randomGround(rng);
    const bool record = trial % 2 == 0;
    for (auto& f : fc) f.setZero();
    for (auto& f : fu) f.setZero();
    culled.kinematics(dc, q, v, g, s, record, false);
    culled.apply(dc, g, s, fc, record);
    unculled.kinematics(du, q, v, g, s, record, true);
    unculled.apply(du, g, s, fu, record);
    for (int b = 0; b < r.model.nbodies(); ++b)
      ASSERT_TRUE((fc[b].array() == fu[b].array()).all()) << "trial " << trial << " body " << b;
    if (!record) continue;
    // the reference: every ground shape, exact, in the stage's order (by reduced body, a body's
    // shapes in shape order)
    forwardKinematics(r.model, d, q, v);
    std::vector<std::pair<int, ContactGeometry>> ref;
    for (int k = 0; k < static_cast<int>(h.shapes.shapes.size()); ++k) {
      const ContactShape& sh = h.shapes.shapes[k];
      if (!sh.ground) continue;
      const Transform& X0 = d.X0[r.body[sh.body]];
      WorldShape w;
      w.c = X0.pointInverse(r.X_body[sh.body].pointInverse(sh.center));
      w.R = X0.E.transpose() * (r.X_body[sh.body].E.transpose() * sh.axes);
      w.a = sh.semi_axes;
      ref.push_back({k, shapeGroundContact(w, g)});
    }
    std::stable_sort(ref.begin(), ref.end(), [&](const auto& a, const auto& b) {
      return r.body[h.shapes.shapes[a.first].body] < r.body[h.shapes.shapes[b.first].body];
    });
    int n = 0;
    for (const auto& [k, c] : ref) {
      if (!(c.depth > 0.0)) continue;
      ASSERT_LT(n, culled.contactCount()) << "trial " << trial << ": shape " << k << " missed, depth " << c.depth;
      EXPECT_EQ(culled.contacts()[n].shape, k) << "trial " << trial;
      EXPECT_NEAR(culled.contacts()[n].depth, c.depth, 1e-12) << "trial " << trial;
      if (h.shapes.shapes[k].segments) ++ellipsoid_contacts;
      ++n;
    }
    ASSERT_EQ(culled.contactCount(), n) << "trial " << trial;
    ASSERT_EQ(unculled.contactCount(), n) << "trial " << trial;
    contacts += n;
    for (int k = 0; k < n; ++k) {
      const Contact& a = culled.contacts()[k];
      const Contact& b = unculled.contacts()[k];
      EXPECT_TRUE(same(a.point, b.point) && same(a.normal, b.normal) && a.depth == b.depth &&
                  a.normal_force == b.normal_force && same(a.friction, b.friction) && same(a.point_body, b.point_body))
          << "trial " << trial << " contact " << k;
      const Vec3 pb = r.X_body[a.body].point(d.X0[r.body[a.body]].point(a.point));  // the outputs' point force
      EXPECT_LT((a.point_body - pb).norm(), 1e-12) << "trial " << trial << " contact " << k;
    }
    for (size_t f = 0; f < culled.footLoads().size(); ++f) {
      const FootLoad& a = culled.footLoads()[f];
      const FootLoad& b = unculled.footLoads()[f];
      EXPECT_TRUE(same(a.force, b.force) && same(a.cop, b.cop) && a.contacts == b.contacts) << "trial " << trial;
      if (a.contacts > 0) continue;
      ++unloaded_feet;  // its closest point to the ground, projected on it
      double best = HUGE_VAL;
      Vec3 cop = Vec3::Zero();
      for (const auto& [k, c] : ref)
        if (h.shapes.shapes[k].body == a.body && -c.depth < best) {
          best = -c.depth;
          cop = c.point;
        }
      cop -= g.distance(cop) * g.normal;
      EXPECT_LT((a.cop - cop).norm(), 1e-12) << "trial " << trial << " foot " << f;
    }
  }
  EXPECT_GT(contacts, 3000);            // the poses touch the ground often,
  EXPECT_GT(ellipsoid_contacts, 1000);  // with segment ellipsoids too (not only the foot spheres),
  EXPECT_GT(unloaded_feet, 1000);       // and lift a foot often (its closest point: footLoads)
}

// A prismatic joint can carry a shape anywhere: a sphere on a slider 3 m below a body held
// 2 m above the ground touches it, and the culled stage finds that contact.
TEST(ContactCull, ATranslatingJointBelowIsNeverCulled) {
  Model m;
  const Inertia I = Inertia::fromMassComInertia(1.0, Vec3::Zero(), 0.01 * Mat3::Identity());
  m.addBody(-1, Joint::free(), Transform(), I, "base", "root");
  m.addBody(0, Joint::revolute(Vec3::UnitX()), Transform(), I, "arm", "hinge");
  m.addBody(1, Joint::prismatic(Vec3::UnitZ()), Transform::translation(Vec3(0, 0, -0.1)), I, "slider", "slide");
  ContactShapes shapes = test::groundSpheres(2, {Vec3::Zero()}, 0.05);
  shapes.feet.clear();  // a foot would be computed anyway (its foot load)
  const ReducedModel r = reduceModel(m, std::vector<char>(m.nv, 0), m.neutral(), true);
  const GroundCull cull(r.model, {2}, {Vec3::Zero()}, {0.05}, {});
  EXPECT_EQ(cull.reach(1), HUGE_VAL);
  EXPECT_EQ(cull.reach(0), HUGE_VAL);
  ContactStage stage(m, r, shapes, nullptr);
  Ground g;
  g.enabled = true;
  VecX q = m.neutral();
  q[2] = 2.0;    // base 2 m up
  q[8] = -1.87;  // the sphere centre at 2 - 0.1 - 1.87 = 0.03: 2 cm deep
  Data d(r.model);
  ExternalForces f(r.model.nbodies(), Force::Zero());
  stage.kinematics(d, q, VecX::Zero(m.nv), g, ContactSettings{}, true, false);
  stage.apply(d, g, ContactSettings{}, f, true);
  ASSERT_EQ(stage.contactCount(), 1);
  EXPECT_NEAR(stage.contacts()[0].depth, 0.02, 1e-12);
}
