// Joint models: configuration-space operations, S and c_J against finite differences,
// the Lie-group helper dexpInv, and input validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/multibody/joint.hpp"
#include "core/spatial/sincos.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;
using anthrodyn::test::randomVector;
using anthrodyn::test::relDiff;

namespace {

struct NamedJoint {
  std::string name;
  Joint joint;
};

Vec3 unit(double x, double y, double z) { return Vec3(x, y, z).normalized(); }

// Every joint type, with both coordinate axes, positive and negative (the fast path in
// Joint::calc) and general axes (the Rodrigues path).
std::vector<NamedJoint> allJoints() {
  return {
      {"fixed", Joint::fixed()},
      {"revolute_z", Joint::revolute(Vec3::UnitZ())},
      {"revolute_general", Joint::revolute(unit(0.3, -0.5, 0.8))},
      {"prismatic", Joint::prismatic(unit(-0.2, 0.9, 0.4))},
      {"universal_yx", Joint::universal(Vec3::UnitY(), Vec3::UnitX())},
      {"universal_negative", Joint::universal(-Vec3::UnitY(), -Vec3::UnitX())},  // the human's wrists, ankles
      {"universal_general", Joint::universal(unit(1, 2, 3), unit(-2, 0.5, 1))},
      {"euler_zxy", Joint::euler("zxy")},
      {"euler_zyz", Joint::euler("zyz")},
      {"euler_signed", Joint::euler(-Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitX())},  // the human's right shoulder
      {"euler_general", Joint::euler(unit(1, 0.2, 0), unit(0.1, 1, 0.3), unit(-0.4, 0.2, 1))},
      {"spherical", Joint::spherical()},
      {"free", Joint::free()},
  };
}

VecX randomConfig(const Joint& J, std::mt19937& rng) {
  VecX q(J.nq);
  const std::vector<double> lo(6, -std::numeric_limits<double>::infinity()), hi(6, std::numeric_limits<double>::infinity());
  J.random(rng, lo.data(), hi.data(), q.data());
  return q;
}

VecX integrated(const Joint& J, const VecX& q, const VecX& v, double dt) {
  VecX out(J.nq);
  J.integrate(q.data(), v.data(), dt, out.data());
  return out;
}

VecX differenced(const Joint& J, const VecX& q0, const VecX& q1) {
  VecX v(J.nv);
  J.difference(q0.data(), q1.data(), v.data());
  return v;
}

// Pose of the child in the joint frame as a 4x4-free pair (R, p).
struct Pose {
  Mat3 R;
  Vec3 p;
};
Pose pose(const Joint& J, const VecX& q) {
  const Transform X = J.transform(q.data());
  return {X.rotation(), X.r};
}

// Distance between two joint configurations measured on the poses (quaternion sign free).
double poseDistance(const Joint& J, const VecX& a, const VecX& b) {
  const Pose A = pose(J, a), B = pose(J, b);
  return (A.R - B.R).norm() + (A.p - B.p).norm();
}

// Spatial velocity of the child relative to the joint frame, in child coordinates, by a
// central difference of the pose along q(t) = q0 (+) t qd. Truncation O(h^2 |qd|^3) and
// rounding O(eps / h): with h = 1e-5 both are below 1e-9.
Motion fdVelocity(const Joint& J, const VecX& q0, const VecX& qd, double h = 1e-5) {
  const Pose P0 = pose(J, q0), Pp = pose(J, integrated(J, q0, qd, h)), Pm = pose(J, integrated(J, q0, qd, -h));
  const Vec3 w = (so3Log(P0.R.transpose() * Pp.R) - so3Log(P0.R.transpose() * Pm.R)) / (2 * h);
  const Vec3 v = P0.R.transpose() * (Pp.p - Pm.p) / (2 * h);
  return spatial(w, v);
}

MatX motionSubspace(const Joint& J, const VecX& q, const VecX& qd, Vec6* cJ = nullptr) {
  MatS S;
  Vec6 c;
  J.motion(q.data(), qd.data(), S, c);
  if (cJ) *cJ = c;
  return MatX(S);
}

}  // namespace

TEST(Joint, DimensionsMatchTheConventionsTable) {
  EXPECT_EQ(Joint::fixed().nq, 0);
  EXPECT_EQ(Joint::revolute(Vec3::UnitX()).nq, 1);
  EXPECT_EQ(Joint::prismatic(Vec3::UnitX()).nv, 1);
  EXPECT_EQ(Joint::universal(Vec3::UnitX(), Vec3::UnitY()).nv, 2);
  EXPECT_EQ(Joint::euler("xyz").nq, 3);
  EXPECT_EQ(Joint::spherical().nq, 4);
  EXPECT_EQ(Joint::spherical().nv, 3);
  EXPECT_EQ(Joint::free().nq, 7);
  EXPECT_EQ(Joint::free().nv, 6);
  EXPECT_EQ(Joint::euler("zxy").axisSequence(), "zxy");
  EXPECT_EQ(Joint::revolute(unit(1, 1, 0)).axisSequence(), "");
}

// q1 = q0 (+) v and v = q1 (-) q0 are inverse maps (for rotations below pi, where the
// logarithm is unique). Both directions, 1e-12: a handful of trig/sqrt evaluations.
TEST(Joint, IntegrateAndDifferenceAreInverse) {
  std::mt19937 rng(1);
  for (const auto& [name, J] : allJoints()) {
    for (int trial = 0; trial < 20; ++trial) {
      const VecX q0 = randomConfig(J, rng);
      const VecX v = randomVector(rng, J.nv, 1.0);  // |rotation| <= sqrt(3) < pi
      const VecX q1 = integrated(J, q0, v, 1.0);
      EXPECT_LT(relDiff(differenced(J, q0, q1), v), 1e-12) << name;
      const VecX q2 = randomConfig(J, rng);
      const VecX d = differenced(J, q0, q2);
      if (J.type == JointType::Spherical || J.type == JointType::Free)
        EXPECT_LT(poseDistance(J, integrated(J, q0, d, 1.0), q2), 1e-12) << name;
      else
        EXPECT_LT(relDiff(integrated(J, q0, d, 1.0), q2), 1e-12) << name;
    }
    // dt scales the velocity: q0 (+) (v, dt) = q0 (+) (v dt, 1).
    const VecX q0 = randomConfig(J, rng), v = randomVector(rng, J.nv);
    EXPECT_LT(poseDistance(J, integrated(J, q0, v, 0.3), integrated(J, q0, VecX(0.3 * v), 1.0)), 1e-14) << name;
  }
}

TEST(Joint, NeutralAndRandomConfigurationsAreValid) {
  std::mt19937 rng(2);
  for (const auto& [name, J] : allJoints()) {
    VecX q(J.nq);
    J.neutral(q.data());
    const Transform X = J.transform(q.data());
    EXPECT_LT((X.E - Mat3::Identity()).norm(), 1e-15) << name << ": neutral is the identity pose";
    EXPECT_LT(X.r.norm(), 1e-15) << name;
    EXPECT_EQ(J.quaternionNormError(q.data()), 0.0) << name;
    for (int trial = 0; trial < 50; ++trial) {
      const VecX r = randomConfig(J, rng);
      EXPECT_TRUE(r.allFinite()) << name;
      EXPECT_LT(J.quaternionNormError(r.data()), 1e-14) << name;
      const Transform Xr = J.transform(r.data());
      EXPECT_LT((Xr.E * Xr.E.transpose() - Mat3::Identity()).norm(), 1e-14) << name << ": rotation orthonormal";
      EXPECT_GT(Xr.E.determinant(), 0.0) << name;
    }
  }
  // Finite limits are honoured by random().
  const Joint J = Joint::euler("zxy");
  const double lo[3] = {-0.1, 0.2, -1.0}, hi[3] = {0.1, 0.3, -0.5};
  for (int trial = 0; trial < 100; ++trial) {
    double q[3];
    J.random(rng, lo, hi, q);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(q[k], lo[k]);
      EXPECT_LE(q[k], hi[k]);
    }
  }
}

TEST(Joint, NormalizeRestoresUnitQuaternionsAndKeepsTheRotation) {
  std::mt19937 rng(3);
  for (const Joint& J : {Joint::spherical(), Joint::free()}) {
    const VecX q = randomConfig(J, rng);
    VecX s = q;
    s.tail<4>() *= 1.7;
    EXPECT_GT(J.quaternionNormError(s.data()), 0.5);
    J.normalize(s.data());
    EXPECT_LT(J.quaternionNormError(s.data()), 1e-15);
    EXPECT_LT(relDiff(s, q), 1e-15);
  }
  // Joints without quaternions are left alone.
  const Joint R = Joint::revolute(Vec3::UnitX());
  double q = 2.5;
  R.normalize(&q);
  EXPECT_EQ(q, 2.5);
}

// v_child = S(q) qd: the spatial velocity of the child relative to the joint frame,
// child coordinates. The FD error bound (see fdVelocity) allows 1e-8 relative.
TEST(Joint, MotionSubspaceMatchesFiniteDifferences) {
  std::mt19937 rng(4);
  for (const auto& [name, J] : allJoints()) {
    if (J.nv == 0) continue;
    for (int trial = 0; trial < 10; ++trial) {
      const VecX q = randomConfig(J, rng), qd = randomVector(rng, J.nv, 2.0);
      const VecX vS = motionSubspace(J, q, qd) * qd;
      EXPECT_LT(relDiff(vS, VecX(fdVelocity(J, q, qd))), 1e-8) << name << " trial " << trial;
    }
  }
}

// c_J = (dS/dt) qd, the apparent derivative in child coordinates along q(t) = q0 (+) t qd.
// Central difference: truncation O(h^2), rounding O(eps/h) ~ 1e-11 at h = 1e-5.
TEST(Joint, BiasAccelerationMatchesFiniteDifferences) {
  std::mt19937 rng(5);
  const double h = 1e-5;
  for (const auto& [name, J] : allJoints()) {
    if (J.nv == 0) continue;
    for (int trial = 0; trial < 10; ++trial) {
      const VecX q = randomConfig(J, rng), qd = randomVector(rng, J.nv, 2.0);
      Vec6 cJ;
      motionSubspace(J, q, qd, &cJ);
      const VecX Sp = motionSubspace(J, integrated(J, q, qd, h), qd) * qd;
      const VecX Sm = motionSubspace(J, integrated(J, q, qd, -h), qd) * qd;
      const VecX fd = (Sp - Sm) / (2 * h);
      EXPECT_LT(relDiff(VecX(cJ), fd), 1e-8) << name << " trial " << trial;
    }
  }
}

// The fused hot-path Joint::calc equals transform() + motion() and vJ = S qd, also
// without velocity (qd = nullptr: vJ = c_J = 0). Same formulas in a different order:
// 1e-14 absolute on O(1) entries.
TEST(Joint, FusedCalcMatchesTransformAndMotion) {
  std::mt19937 rng(6);
  for (const auto& [name, J] : allJoints()) {
    for (int trial = 0; trial < 10; ++trial) {
      const VecX q = randomConfig(J, rng), qd = randomVector(rng, J.nv, 2.0);
      MatS S1, S2;
      Vec6 c1, c2;
      Motion vJ;
      Transform X2;
      const Transform X1 = J.transform(q.data());
      J.motion(q.data(), qd.data(), S1, c1);
      J.calc(q.data(), qd.data(), X2, S2, c2, vJ);
      EXPECT_LT((X1.E - X2.E).norm() + (X1.r - X2.r).norm(), 1e-14) << name;
      ASSERT_EQ(S2.cols(), J.nv) << name;
      EXPECT_LT((S1 - S2).norm(), 1e-14) << name;
      EXPECT_LT((c1 - c2).norm(), 1e-13) << name;
      EXPECT_LT((vJ - S1 * qd).norm(), 1e-13) << name;
      J.calc(q.data(), nullptr, X2, S2, c2, vJ);
      EXPECT_EQ(vJ.norm(), 0.0) << name;
      EXPECT_EQ(c2.norm(), 0.0) << name;
    }
  }
}

// dexpInv: along q(t) = q0 (+) u(t) with body velocity xi, du/dt = dexp^-1(u) xi. The
// implementation truncates the series after the ad_u^2 term; the next (Bernoulli B4)
// term is -1/720 ad_u^4 xi, so the error is below |u|^4 |xi| / 720 * (a few) and must
// shrink ~16x when u halves. A wrong 1/2 or 1/12 coefficient would leave an O(|u|) or
// O(|u|^2) error that fails both checks.
TEST(Joint, DexpInvReproducesTheTangentDerivative) {
  std::mt19937 rng(7);
  const double h = 1e-5;
  for (const auto& [name, J] : allJoints()) {
    if (J.nv == 0) continue;
    for (int trial = 0; trial < 5; ++trial) {
      const VecX q0 = randomConfig(J, rng), xi = randomVector(rng, J.nv, 1.0), dir = randomVector(rng, J.nv, 1.0);
      double prev_err = -1.0;
      for (double scale : {0.2, 0.1}) {
        const VecX u = scale * dir;
        const VecX q = integrated(J, q0, u, 1.0);
        // The true motion from q with body velocity xi, re-expressed as a displacement from q0.
        const VecX up = differenced(J, q0, integrated(J, q, xi, h));
        const VecX um = differenced(J, q0, integrated(J, q, xi, -h));
        const VecX fd = (up - um) / (2 * h);
        VecX du(J.nv);
        J.dexpInv(u.data(), xi.data(), du.data());
        const double err = (du - fd).norm();
        const double un = u.norm();
        EXPECT_LT(err, 1e-9 + un * un * un * un * xi.norm()) << name << " |u| = " << un;
        if (J.type == JointType::Spherical || J.type == JointType::Free) {
          if (prev_err > 0) {
            EXPECT_LT(err, prev_err / 8.0) << name << ": error must fall ~16x when u halves";
          }
        } else {
          EXPECT_LT(err, 1e-9) << name << ": vector-space joints: du/dt = xi exactly";
        }
        prev_err = err;
      }
    }
  }
}

TEST(Joint, So3ExpAndLogAreInverse) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 phi = randomVector(rng, 3, 1.7);  // |phi| < 3 < pi
    EXPECT_LT((so3Log(so3Exp(phi)) - phi).norm(), 1e-12);
  }
  const Vec3 tiny(1e-9, -2e-9, 3e-10);
  EXPECT_LT((so3Log(so3Exp(tiny)) - tiny).norm(), 1e-20);
}

namespace {
// Runs f, expects std::invalid_argument whose message contains every fragment.
template <class F>
void expectInvalid(F&& f, const std::vector<std::string>& fragments) {
  try {
    f();
    ADD_FAILURE() << "no exception thrown";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const auto& frag : fragments) EXPECT_NE(msg.find(frag), std::string::npos) << "message: " << msg;
  }
}
}  // namespace

TEST(Joint, BadAxesAndSequencesAreRejectedWithClearMessages) {
  expectInvalid([] { Joint::revolute(Vec3::Zero()); }, {"revolute", "axis", "non-zero"});
  expectInvalid([] { Joint::prismatic(Vec3(std::nan(""), 0, 1)); }, {"prismatic", "finite"});
  expectInvalid([] { Joint::universal(Vec3::UnitX(), Vec3(0, 0, 1e-14)); }, {"universal", "axis 1"});
  expectInvalid([] { Joint::euler(Vec3::UnitX(), Vec3::UnitY(), Vec3(INFINITY, 0, 0)); }, {"euler", "axis 2"});
  expectInvalid([] { Joint::euler("xy"); }, {"\"xy\"", "3 letters"});
  expectInvalid([] { Joint::euler("xqz"); }, {"\"xqz\"", "x, y or z"});
  expectInvalid([] { jointTypeFromName("hinge"); }, {"\"hinge\"", "revolute", "free"});
  EXPECT_EQ(jointTypeFromName("spherical"), JointType::Spherical);
  for (JointType t : {JointType::Fixed, JointType::Revolute, JointType::Prismatic, JointType::Universal,
                      JointType::Euler, JointType::Spherical, JointType::Free})
    EXPECT_EQ(jointTypeFromName(jointTypeName(t)), t);
  // Axes are normalised on construction.
  EXPECT_NEAR(Joint::revolute(Vec3(0, 3, 4)).axes[0].norm(), 1.0, 1e-15);
}

// core/spatial/sincos.hpp against the C library: about 1 ulp over the range joints see, the
// octant boundaries, negative angles, and the fallback beyond 2^30 and for NaN/inf.
TEST(SinCos, MatchesTheCLibraryToAboutOneUlp) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-200.0, 200.0);
  std::vector<double> xs = {0.0, -0.0, 1e-300, -1e-10, 0.5, 3.14159265358979323846 / 4, 3.14159265358979323846 / 2,
                            3.14159265358979323846, -3.14159265358979323846, 1e6, -7.5e8, 2e9, 1e300};
  for (int k = 0; k < 100000; ++k) xs.push_back(U(rng));
  for (int k = -64; k <= 64; ++k) xs.push_back(k * 3.14159265358979323846 / 4);  // octant edges
  double worst = 0.0;
  for (double x : xs) {
    double s, c;
    sinCos(x, s, c);
    // Absolute error: both lie in [-1, 1]; 2.3e-16 = about 1 ulp of 1 (the reduction of
    // |x| up to 200 adds a few 1e-17).
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
    EXPECT_LE(std::abs(s - std::sin(x)), 2.3e-16 * std::max(1.0, std::abs(x) / 1e6)) << x;
    EXPECT_LE(std::abs(c - std::cos(x)), 2.3e-16 * std::max(1.0, std::abs(x) / 1e6)) << x;
  }
  EXPECT_GT(worst, 0.0);  // a different implementation, not a call to the same one
  double s, c;
  sinCos(std::nan(""), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  sinCos(INFINITY, s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}
