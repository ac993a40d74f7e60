// Spatial vector algebra (Featherstone, "Rigid Body Dynamics Algorithms" (RBDA) ch. 2).
//
// Conventions (binding for the whole project, see docs/conventions.md):
//  * Motion vectors are [w; v] and force vectors [n; f]: angular part first.
//  * A Transform X = B_X_A maps motion coordinates from frame A to frame B.
//    It is stored as (E, r): E rotates A coordinates into B coordinates and r is
//    the position of B's origin expressed in A coordinates (RBDA eq. 2.24):
//        B_X_A = [ E      0 ]
//                [ -E rx  E ]
//    Forces transform with X* = X^-T.
//  * Spatial inertia of a rigid body about its own frame origin, from mass m,
//    CoM c and rotational inertia Ic about the CoM (RBDA eq. 2.63):
//        I = [ Ic + m cx cx^T   m cx ]
//            [ m cx^T           m 1  ]
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace anthrodyn {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
using Quat = Eigen::Quaterniond;

/// Spatial motion vector [w; v] and spatial force vector [n; f] (angular first).
using Motion = Vec6;
using Force = Vec6;

/// Skew-symmetric cross-product matrix: skew(a) b = a x b.
inline Mat3 skew(const Vec3& a) {
  Mat3 m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

inline Vec3 angular(const Vec6& m) { return m.head<3>(); }
inline Vec3 linear(const Vec6& m) { return m.tail<3>(); }
// The small helpers below are forced inline: they sit in every inner loop and GCC
// otherwise emits some of them out of line (seen in callgrind on ABA).
EIGEN_ALWAYS_INLINE Vec6 spatial(const Vec3& ang, const Vec3& lin) {
  Vec6 r;
  r.head<3>() = ang;
  r.tail<3>() = lin;
  return r;
}

/// Motion cross product  m x n  (RBDA eq. 2.31, "crm").
EIGEN_ALWAYS_INLINE Motion crossMotion(const Motion& m, const Motion& n) {
  const Vec3 w = m.head<3>(), v = m.tail<3>();
  const Vec3 nw = n.head<3>(), nv = n.tail<3>();
  return spatial(w.cross(nw), w.cross(nv) + v.cross(nw));
}

/// Force cross product  m x* f  (RBDA eq. 2.32, "crf").
EIGEN_ALWAYS_INLINE Force crossForce(const Motion& m, const Force& f) {
  const Vec3 w = m.head<3>(), v = m.tail<3>();
  const Vec3 n = f.head<3>(), fl = f.tail<3>();
  return spatial(w.cross(n) + v.cross(fl), w.cross(fl));
}

/// 6x6 matrix of m x (RBDA "crm(v)").
inline Mat6 crmMatrix(const Motion& m) {
  Mat6 r = Mat6::Zero();
  const Mat3 w = skew(m.head<3>()), v = skew(m.tail<3>());
  r.topLeftCorner<3, 3>() = w;
  r.bottomLeftCorner<3, 3>() = v;
  r.bottomRightCorner<3, 3>() = w;
  return r;
}

/// 6x6 matrix of m x* (= -crm(m)^T).
inline Mat6 crfMatrix(const Motion& m) { return -crmMatrix(m).transpose(); }

/// Plücker transform B_X_A = (E, r); see the header comment for the convention.
struct Transform {
  Mat3 E = Mat3::Identity();  ///< rotation taking A coordinates to B coordinates
  Vec3 r = Vec3::Zero();      ///< origin of B expressed in A coordinates

  Transform() = default;
  Transform(const Mat3& E_, const Vec3& r_) : E(E_), r(r_) {}

  static Transform identity() { return Transform(); }
  /// Frame B is frame A rotated by R (columns of R = B's axes in A) and moved to p (in A).
  static Transform fromPose(const Mat3& R, const Vec3& p) { return Transform(R.transpose(), p); }
  static Transform translation(const Vec3& p) { return Transform(Mat3::Identity(), p); }

  /// Rotation of frame B relative to A (B's axes in A coordinates) = E^T.
  Mat3 rotation() const { return E.transpose(); }

  /// X m for a motion vector.
  EIGEN_ALWAYS_INLINE Motion apply(const Motion& m) const {
    const Vec3 w = m.head<3>();
    return spatial(E * w, E * (m.tail<3>() - r.cross(w)));
  }
  /// X^-1 m for a motion vector (B coordinates back to A).
  EIGEN_ALWAYS_INLINE Motion applyInverse(const Motion& m) const {
    const Vec3 w = E.transpose() * m.head<3>();
    return spatial(w, E.transpose() * m.tail<3>() + r.cross(w));
  }
  /// X* f for a force vector (A coordinates to B).
  EIGEN_ALWAYS_INLINE Force applyForce(const Force& f) const {
    const Vec3 fl = f.tail<3>();
    return spatial(E * (f.head<3>() - r.cross(fl)), E * fl);
  }
  /// X^T f for a force vector (B coordinates back to A) = (X*)^-1 f.
  EIGEN_ALWAYS_INLINE Force applyTransposeForce(const Force& f) const {
    const Vec3 fl = E.transpose() * f.tail<3>();
    return spatial(E.transpose() * f.head<3>() + r.cross(fl), fl);
  }
  /// Composition: (C_X_B) * (B_X_A) = C_X_A.
  EIGEN_ALWAYS_INLINE Transform operator*(const Transform& b) const { return Transform(E * b.E, b.r + b.E.transpose() * r); }
  Transform inverse() const { return Transform(E.transpose(), -(E * r)); }

  /// Transform a point given in A coordinates into B coordinates.
  Vec3 point(const Vec3& pA) const { return E * (pA - r); }
  /// Transform a point given in B coordinates into A coordinates.
  Vec3 pointInverse(const Vec3& pB) const { return E.transpose() * pB + r; }

  /// Dense 6x6 motion transform matrix.
  Mat6 matrix() const {
    Mat6 X = Mat6::Zero();
    X.topLeftCorner<3, 3>() = E;
    X.bottomRightCorner<3, 3>() = E;
    X.bottomLeftCorner<3, 3>() = -E * skew(r);
    return X;
  }
};

/// Pose of a frame as 7 doubles [px, py, pz, qx, qy, qz, qw] -- a free joint's configuration,
/// quaternion (x, y, z, w) -- from X = frame_X_world (position p = X.r, rotation R = X.E^T).
inline void poseToArray(const Transform& X, double* out) {
  const Quat r(X.rotation());
  out[0] = X.r.x();
  out[1] = X.r.y();
  out[2] = X.r.z();
  out[3] = r.x();
  out[4] = r.y();
  out[5] = r.z();
  out[6] = r.w();
}
/// The inverse of poseToArray (the quaternion is normalised first).
inline Transform poseFromArray(const double* p7) {
  const Mat3 R = Eigen::Map<const Quat>(p7 + 3).normalized().toRotationMatrix();
  return Transform(R.transpose(), Vec3(p7[0], p7[1], p7[2]));
}

/// Rigid-body spatial inertia about a frame origin (RBDA eq. 2.63), stored as
/// mass m, first moment h = m c and rotational inertia Ibar about the origin.
struct Inertia {
  double m = 0.0;
  Vec3 h = Vec3::Zero();
  Mat3 Ibar = Mat3::Zero();  ///< = Ic - m cx cx (about the frame origin)

  Inertia() = default;
  /// From mass, CoM position c and rotational inertia Ic about the CoM.
  static Inertia fromMassComInertia(double mass, const Vec3& c, const Mat3& Ic) {
    Inertia I;
    I.m = mass;
    I.h = mass * c;
    const Mat3 cx = skew(c);
    I.Ibar = Ic - mass * cx * cx;
    return I;
  }
  Vec3 com() const { return m > 0.0 ? Vec3(h / m) : Vec3::Zero(); }
  /// Rotational inertia about the CoM.
  Mat3 inertiaAboutCom() const {
    if (m <= 0.0) return Ibar;
    const Mat3 cx = skew(com());
    return Ibar + m * cx * cx;
  }
  /// I v for a motion vector (gives the momentum as a force vector).
  EIGEN_ALWAYS_INLINE Force apply(const Motion& v) const {
    const Vec3 w = v.head<3>(), lin = v.tail<3>();
    return spatial(Ibar * w + h.cross(lin), m * lin - h.cross(w));
  }
  Mat6 matrix() const {
    Mat6 I;
    matrix(I);
    return I;
  }
  /// The 6x6 matrix written into I (in place: no temporary to copy).
  void matrix(Mat6& I) const {
    const Mat3 hx = skew(h);
    I.topLeftCorner<3, 3>() = Ibar;
    I.topRightCorner<3, 3>() = hx;
    I.bottomLeftCorner<3, 3>() = -hx;
    I.bottomRightCorner<3, 3>() = m * Mat3::Identity();
  }
  /// The same body's inertia expressed in frame A, given X = B_X_A with this inertia in B:
  /// I_A = X^T I_B X (RBDA eq. 2.66).
  Inertia transformedToParent(const Transform& X) const {
    // Rotate to A's axes, then shift the reference point by r (RBDA eq. 2.68 inverse).
    Inertia out;
    const Mat3 Et = X.E.transpose();
    const Vec3 hA = Et * h;  // first moment about B origin, A axes
    const Mat3 IA = Et * Ibar * X.E;
    out.m = m;
    out.h = hA + m * X.r;
    const Mat3 rx = skew(X.r), hx = skew(hA);
    out.Ibar = IA - rx * hx - skew(hA + m * X.r) * rx;
    return out;
  }
  Inertia operator+(const Inertia& o) const {
    Inertia s;
    s.m = m + o.m;
    s.h = h + o.h;
    s.Ibar = Ibar + o.Ibar;
    return s;
  }
};

/// Articulated-body inertia transform to the parent frame: I_A = X^T I_B X for a
/// general symmetric 6x6 inertia (RBDA eq. 2.66), with X = B_X_A.
///
/// Structured instead of two dense 6x6 products: X = diag(E, E) T with T = [1 0; -rx 1],
/// so with I_B = [A B; B^T C] and the rotated blocks A' = E^T A E, B' = E^T B E,
/// C' = E^T C E (symmetric A, C):
///     I_A = T^T I' T = [ A' + rx B'^T - (B' + rx C') rx    B' + rx C' ]
///                      [ (B' + rx C')^T                    C'          ]
/// Products with rx are written as cross products.
inline void addTransformedInertiaToParent(const Transform& X, const Mat6& IB, Mat6& out);
inline Mat6 transformInertiaToParent(const Transform& X, const Mat6& IB) {
  Mat6 out = Mat6::Zero();
  addTransformedInertiaToParent(X, IB, out);
  return out;
}

/// out += X^T IB X (the same structured product, accumulated in place: what pass 2 of the
/// articulated-body recursions does for every body, IA_parent += Xup^T Ia Xup).
inline void addTransformedInertiaToParent(const Transform& X, const Mat6& IB, Mat6& out) {
  // Plain scalar loops: on 3x3 blocks GCC turns Eigen's SSE packets into shuffles that
  // cost more than the arithmetic (callgrind); these unroll into straight FMAs.
  const Mat3& E = X.E;
  const double r[3] = {X.r.x(), X.r.y(), X.r.z()};
  double AE[3][3], BE[3][3], CE[3][3];  // A E, B E, C E
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double a = 0.0, b = 0.0, c = 0.0;
      for (int k = 0; k < 3; ++k) {
        a += IB(i, k) * E(k, j);
        b += IB(i, 3 + k) * E(k, j);
        c += IB(3 + i, 3 + k) * E(k, j);
      }
      AE[i][j] = a;
      BE[i][j] = b;
      CE[i][j] = c;
    }
  double A[3][3], B[3][3], C[3][3];  // E^T (.) : A', C' symmetric (upper computed, mirrored)
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double b = 0.0;
      for (int k = 0; k < 3; ++k) b += E(k, i) * BE[k][j];
      B[i][j] = b;
      if (j < i) continue;
      double a = 0.0, c = 0.0;
      for (int k = 0; k < 3; ++k) {
        a += E(k, i) * AE[k][j];
        c += E(k, i) * CE[k][j];
      }
      A[i][j] = A[j][i] = a;
      C[i][j] = C[j][i] = c;
    }
  auto cross = [](const double* u, const double* v, double* w) {
    w[0] = u[1] * v[2] - u[2] * v[1];
    w[1] = u[2] * v[0] - u[0] * v[2];
    w[2] = u[0] * v[1] - u[1] * v[0];
  };
  double BA[3][3];  // BA = B' + rx C' (column k: B'_k + r x C'_k; C' symmetric, so C'_k = row k)
  double RBt[3][3];  // RBt[k] = r x (row k of B') = column k of rx B'^T
  for (int k = 0; k < 3; ++k) {
    double rc[3];
    cross(r, C[k], rc);
    for (int i = 0; i < 3; ++i) BA[i][k] = B[i][k] + rc[i];
    cross(r, B[k], RBt[k]);
  }
  for (int i = 0; i < 3; ++i) {
    double BAr[3];  // row i of BA rx = (row i of BA) x r
    cross(BA[i], r, BAr);
    for (int j = i; j < 3; ++j) {  // upper triangle, mirrored: the result stays exactly symmetric
      const double x = A[i][j] + RBt[j][i] - BAr[j];
      out(i, j) += x;
      if (j != i) out(j, i) += x;
    }
    for (int j = 0; j < 3; ++j) {
      out(i, 3 + j) += BA[i][j];
      out(3 + j, i) += BA[i][j];
      out(3 + i, 3 + j) += C[i][j];
    }
  }
}

/// Reference: the same product with the dense 6x6 matrix of X (for tests).
inline Mat6 transformInertiaToParentDense(const Transform& X, const Mat6& IB) {
  const Mat6 Xm = X.matrix();
  return Xm.transpose() * IB * Xm;
}

}  // namespace anthrodyn
