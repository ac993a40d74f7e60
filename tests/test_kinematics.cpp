// Forward kinematics: velocities and accelerations against finite differences of poses.
#include <gtest/gtest.h>

#include "core/algorithms/world_kinematics.hpp"
#include "core/human/human.hpp"
#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;
using anthrodyn::test::randomVector;
using anthrodyn::test::relDiff;

namespace {

struct WorldPoses {
  std::vector<Mat3> R;
  std::vector<Vec3> p;
};

WorldPoses poses(const Model& model, Data& d, const VecX& q) {
  forwardKinematics(model, d, q);
  WorldPoses w;
  for (int i = 0; i < model.nbodies(); ++i) {
    w.R.push_back(bodyRotationWorld(d, i));
    w.p.push_back(bodyPointWorld(d, i, Vec3::Zero()));
  }
  return w;
}

}  // namespace

// Body velocity [w; v] in body coordinates from central differences of the world pose
// along q(t) = q (+) t v: w = log(R0^T R(+-h)) / (2h), v = R0^T (p(h) - p(-h)) / (2h).
// h = 1e-5: truncation O(h^2 |v|^3) ~ 1e-10, rounding ~ 1e-11 -> 1e-8 relative.
TEST(Kinematics, VelocitiesMatchFiniteDifferencesOfPoses) {
  for (unsigned seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    const Model model = makeRandomTree(rng, 24);
    Data d(model);
    const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv);
    const double h = 1e-5;
    VecX qp, qm;
    model.integrate(q, v, h, qp);
    model.integrate(q, v, -h, qm);
    const WorldPoses P = poses(model, d, qp), M = poses(model, d, qm), C = poses(model, d, q);
    forwardKinematics(model, d, q, v);
    VecX fd(6 * model.nbodies()), an(6 * model.nbodies());
    for (int i = 0; i < model.nbodies(); ++i) {
      const Vec3 w = (so3Log(C.R[i].transpose() * P.R[i]) - so3Log(C.R[i].transpose() * M.R[i])) / (2 * h);
      const Vec3 lin = C.R[i].transpose() * (P.p[i] - M.p[i]) / (2 * h);
      fd.segment<6>(6 * i) = spatial(w, lin);
      an.segment<6>(6 * i) = d.v[i];
    }
    EXPECT_LT(relDiff(an, fd), 1e-8) << "seed " << seed;
    // World point velocity helper against the same finite difference, on a body point.
    const Vec3 pt(0.1, -0.2, 0.05);
    for (int i = 0; i < model.nbodies(); ++i) {
      const Vec3 fdp = ((P.p[i] + P.R[i] * pt) - (M.p[i] + M.R[i] * pt)) / (2 * h);
      EXPECT_LT((bodyPointVelocityWorld(d, i, pt) - fdp).norm(), 1e-8 * (1 + fdp.norm())) << "body " << i;
    }
  }
}

// Spatial acceleration in body coordinates = apparent derivative of the body-coordinate
// velocity (the v x v term vanishes). Along q(t) = q (+) (t v + t^2/2 a), qd(t) = v + t a
// (the body velocity of the quaternion joints differs from du/dt only at O(t^2)).
// Central difference of d.v with h = 1e-5 -> 1e-8 relative.
TEST(Kinematics, AccelerationsMatchFiniteDifferencesOfVelocities) {
  for (unsigned seed : {4u, 5u}) {
    std::mt19937 rng(seed);
    const Model model = makeRandomTree(rng, 24);
    Data d(model);
    const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv), a = randomVector(rng, model.nv);
    const double h = 1e-5;
    auto velocitiesAt = [&](double t) {
      VecX qt;
      model.integrate(q, VecX(t * v + 0.5 * t * t * a), 1.0, qt);
      forwardKinematics(model, d, qt, VecX(v + t * a));
      VecX out(6 * model.nbodies());
      for (int i = 0; i < model.nbodies(); ++i) out.segment<6>(6 * i) = d.v[i];
      return out;
    };
    const VecX fd = (velocitiesAt(h) - velocitiesAt(-h)) / (2 * h);
    forwardKinematics(model, d, q, v, a);
    VecX an(6 * model.nbodies());
    for (int i = 0; i < model.nbodies(); ++i) an.segment<6>(6 * i) = d.a[i];
    EXPECT_LT(relDiff(an, fd), 1e-8) << "seed " << seed;
  }
}

// Bookkeeping: X0 = Xup X0_parent, Xup = Xj Xtree, all three overloads agree on poses.
TEST(Kinematics, TransformsComposeAlongTheTree) {
  std::mt19937 rng(6);
  const Model model = makeRandomTree(rng, 24);
  Data d1(model), d2(model);
  const VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv);
  forwardKinematics(model, d1, q);
  forwardKinematics(model, d2, q, v, VecX::Zero(model.nv));
  for (int i = 0; i < model.nbodies(); ++i) {
    const int p = model.parent[i];
    const Transform X0 = p < 0 ? d1.Xup[i] : d1.Xup[i] * d1.X0[p];
    EXPECT_LT((X0.E - d1.X0[i].E).norm() + (X0.r - d1.X0[i].r).norm(), 1e-14);
    const Transform Xup = d1.Xj[i] * model.Xtree[i];
    EXPECT_LT((Xup.E - d1.Xup[i].E).norm() + (Xup.r - d1.Xup[i].r).norm(), 1e-14);
    EXPECT_LT((d1.X0[i].E - d2.X0[i].E).norm() + (d1.X0[i].r - d2.X0[i].r).norm(), 1e-15);
  }
}

// Neutral humanoid: anatomical position, every segment frame parallel to the world.
TEST(Kinematics, NeutralHumanoidFramesAreParallelToTheWorld) {
  const Model model = makeHumanoidTree();
  Data d(model);
  forwardKinematics(model, d, model.neutral());
  for (int i = 0; i < model.nbodies(); ++i)
    EXPECT_LT((bodyRotationWorld(d, i) - Mat3::Identity()).norm(), 1e-15) << model.body_names[i];
  const int head = model.bodyIndex("head"), foot = model.bodyIndex("r_foot");
  EXPECT_GT(bodyPointWorld(d, head, Vec3::Zero()).z(), bodyPointWorld(d, foot, Vec3::Zero()).z());  // z up
}

// worldPoseVelocityStep (the contact stage's kinematics: world axes, two-column rotations for
// coordinate axes) against the body-frame recursion bodyVelocityStep (Joint::calc, X0 = Xup
// X0_p): the same poses, and world-axes velocities equal to the body-frame ones rotated to the
// world, up to rounding, on random trees (every joint type, general and coordinate axes,
// rotated Xtree) and the anthropometric human (signed axes).
TEST(Kinematics, WorldPoseVelocityStepMatchesTheBodyFrameRecursion) {
  std::mt19937 rng(17);
  std::vector<Model> models;
  for (int k = 0; k < 4; ++k) models.push_back(makeRandomTree(rng, 24, k % 2 == 0));
  models.push_back(buildHuman(HumanParams{}));
  int rotational = 0;
  for (const Model& model : models) {
    Data ref(model), d(model);
    std::vector<WorldMotion> W(model.nbodies());
    for (int i = 0; i < model.nbodies(); ++i) rotational += model.parent[i] >= 0 && d.joint_code[i].rotational;
    for (int trial = 0; trial < 50; ++trial) {
      const VecX q = model.randomConfiguration(rng), v = 3.0 * randomVector(rng, model.nv);
      forwardKinematics(model, ref, q, v);
      for (int i = 0; i < model.nbodies(); ++i) worldPoseVelocityStep(model, d, i, q, v, W.data());
      for (int i = 0; i < model.nbodies(); ++i) {
        const double scale = 1.0 + ref.X0[i].r.norm() + ref.v[i].norm();
        EXPECT_LT((d.X0[i].E - ref.X0[i].E).cwiseAbs().maxCoeff(), 1e-14) << model.body_names[i];
        EXPECT_LT((d.X0[i].r - ref.X0[i].r).cwiseAbs().maxCoeff(), 1e-14 * scale) << model.body_names[i];
        EXPECT_LT((W[i].R - ref.X0[i].E.transpose()).cwiseAbs().maxCoeff(), 1e-14);
        EXPECT_LT((W[i].r - ref.X0[i].r).cwiseAbs().maxCoeff(), 1e-14 * scale);
        EXPECT_LT((W[i].w - bodyRotationWorld(ref, i) * ref.v[i].head<3>()).cwiseAbs().maxCoeff(), 1e-13 * scale);
        EXPECT_LT((W[i].u - bodyRotationWorld(ref, i) * ref.v[i].tail<3>()).cwiseAbs().maxCoeff(), 1e-13 * scale);
      }
    }
  }
  EXPECT_GT(rotational, 40);  // most bodies take the world-axes route, not the fallback
}
