// Joint models: transform, motion subspace S(q), bias c_J = dS/dt qdot, and the
// configuration-space operations (integrate, difference, neutral, random, normalise).
//
// Every joint connects a parent frame (the joint frame, placed on the parent body by the
// model's `Xtree`) to the child body frame. Xj(q) = child_X_jointframe. S is expressed
// in child coordinates (RBDA sec. 4.4), so v_child = Xj v_parent' + S qdot.
//
// | type       | nq | nv | q                              | v                                  |
// |------------|----|----|--------------------------------|------------------------------------|
// | Fixed      | 0  | 0  |                                |                                    |
// | Revolute   | 1  | 1  | angle about `axes[0]`          | angle rate                         |
// | Prismatic  | 1  | 1  | displacement along `axes[0]`   | rate                               |
// | Universal  | 2  | 2  | Cardan angles about axes[0..1] | angle rates                        |
// | Euler      | 3  | 3  | angles about axes[0..2]        | angle rates                        |
// | Spherical  | 4  | 3  | quaternion (x, y, z, w)        | angular velocity in the child frame|
// | Free       | 7  | 6  | position (3), quaternion (4)   | [w; v] of the child in child frame |
//
// Universal and Euler joints rotate successively: R = R(a0, q0) R(a1, q1) [R(a2, q2)],
// each axis expressed in the frame produced by the rotations before it (intrinsic
// sequence). At a middle angle of +-90 deg with orthogonal first/last axes the joint
// is in gimbal lock: S loses rank and the dynamics are singular there.
#pragma once

#include <random>
#include <string>

#include "core/spatial/sincos.hpp"
#include "core/spatial/spatial.hpp"

namespace anthrodyn {

enum class JointType { Fixed, Revolute, Prismatic, Universal, Euler, Spherical, Free };

/// Name used in files and messages ("fixed", "revolute", ...).
const char* jointTypeName(JointType t);
/// Parse a joint type name; throws std::invalid_argument naming the value and the choices.
JointType jointTypeFromName(const std::string& name);

/// Motion subspace with at most 6 columns, stored inline (no heap).
using MatS = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6>;

struct Joint {
  JointType type = JointType::Fixed;
  Vec3 axes[3] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};  ///< unit axes in the joint frame
  int nq = 0;
  int nv = 0;

  static Joint fixed();
  static Joint revolute(const Vec3& axis);
  static Joint prismatic(const Vec3& axis);
  static Joint universal(const Vec3& a0, const Vec3& a1);
  static Joint euler(const Vec3& a0, const Vec3& a1, const Vec3& a2);
  /// Euler joint from an axis sequence such as "zxy" (letters x, y, z; three of them).
  static Joint euler(const std::string& sequence);
  static Joint spherical();
  static Joint free();

  /// Number of rotation axes of a revolute/universal/Euler joint (0 otherwise).
  int rotationAxes() const {
    return type == JointType::Revolute ? 1 : type == JointType::Universal ? 2 : type == JointType::Euler ? 3 : 0;
  }
  /// For revolute, universal and Euler joints the sequence as letters when the axes are
  /// coordinate axes (e.g. "zxy"), else an empty string.
  std::string axisSequence() const;

  /// Xj = child_X_jointframe at configuration q (pointer to this joint's nq values).
  Transform transform(const double* q) const;
  /// Motion subspace S(q) (6 x nv, child coordinates) and c_J = (dS/dt) qdot.
  void motion(const double* q, const double* qd, MatS& S, Vec6& cJ) const;
  /// transform(), motion() and the joint velocity vJ = S qd in one pass that shares the
  /// per-axis rotations (the hot path of every recursive algorithm; equal to the two
  /// calls above up to rounding). qd may be nullptr (zero velocity: cJ = vJ = 0).
  void calc(const double* q, const double* qd, Transform& Xj, MatS& S, Vec6& cJ, Motion& vJ) const;

  /// Revolute, universal and Euler joints, for their kinematics in another frame F (the
  /// tree-aligned frames of aba.hpp): given M = the joint frame's axes in F (columns), writes
  /// s[k] = axis k in F, the columns of the angular part of S in F, and replaces M with the
  /// child body's axes in F:
  ///     s[k] = M R(a_0, q_0) ... R(a_{k-1}, q_{k-1}) a_k,   M <- M R(a_0, q_0) ... R(a_{n-1}, q_{n-1}).
  /// Rotations about coordinate axes, positive or negative, mix two columns of M (no 3 x 3
  /// product). `codes`, if given, holds signedCoordinateAxisCode(axes[k]) (cached by the
  /// caller), else it is computed.
  /// Equal to M transform(q).E^T and M Xj^T S of calc() up to rounding.
  EIGEN_ALWAYS_INLINE void rotateAxes(const double* q, Mat3& M, Vec3* s, const signed char* codes = nullptr) const;

  /// qout = q (+) v*dt on the joint's configuration manifold (exponential map). Inline: the
  /// coordinates of revolute, prismatic, universal and Euler joints just add up (Fixed: nq = 0);
  /// a quaternion's exponential map (spherical, free) is integrateQuaternion's.
  void integrate(const double* q, const double* v, double dt, double* qout) const {
    if (type == JointType::Spherical || type == JointType::Free) return integrateQuaternion(q, v, dt, qout);
    for (int k = 0; k < nq; ++k) qout[k] = q[k] + v[k] * dt;
  }
  void integrateQuaternion(const double* q, const double* v, double dt, double* qout) const;
  /// v such that q1 = q0 (+) v (the inverse of integrate with dt = 1).
  void difference(const double* q0, const double* q1, double* v) const;
  /// Right-trivialised tangent map used by the Lie-group RK4: given the tangent
  /// displacement u (q = q0 (+) u) and the velocity xi, returns du/dt =
  /// dexp_{-u}^{-1}(xi) to fourth order (xi + 1/2 ad_u xi + 1/12 ad_u ad_u xi).
  void dexpInv(const double* u, const double* xi, double* out) const;
  void neutral(double* q) const;
  void random(std::mt19937& rng, const double* lower, const double* upper, double* q) const;
  /// Normalise quaternion parts in place.
  void normalize(double* q) const;
  /// Largest | |quat| - 1 | among this joint's quaternion parts (0 if none).
  double quaternionNormError(const double* q) const;
};

/// 0, 1 or 2 if `a` is exactly the unit x, y or z axis, else -1.
inline int coordinateAxisIndex(const Vec3& a) {
  if (a.x() == 1.0 && a.y() == 0.0 && a.z() == 0.0) return 0;
  if (a.x() == 0.0 && a.y() == 1.0 && a.z() == 0.0) return 1;
  if (a.x() == 0.0 && a.y() == 0.0 && a.z() == 1.0) return 2;
  return -1;
}

/// coordinateAxisIndex extended to the negative axes: 0, 1, 2 for +x, +y, +z, 3, 4, 5 for
/// -x, -y, -z (a rotation by theta about -e_i is one by -theta about e_i), else -1. The
/// human's joints use both signs (its DOF table: -y flexes the hip, ...).
inline int signedCoordinateAxisCode(const Vec3& a) {
  const int i = coordinateAxisIndex(a);
  if (i >= 0) return i;
  const int j = coordinateAxisIndex(-a);
  return j >= 0 ? j + 3 : -1;
}

/// Rotation by an angle (c = cos, s = sin) about the unit axis a (Rodrigues' formula:
/// R = c 1 + s [a]x + (1 - c) a a^T).
inline Mat3 axisAngleRotation(const Vec3& a, double c, double s) {
  Mat3 R = (1.0 - c) * (a * a.transpose());
  R.diagonal().array() += c;
  R(0, 1) -= s * a.z();
  R(1, 0) += s * a.z();
  R(0, 2) += s * a.y();
  R(2, 0) -= s * a.y();
  R(1, 2) -= s * a.x();
  R(2, 1) += s * a.x();
  return R;
}

/// M <- M R(axis i, theta) for the coordinate axis i with cyclic successors j, k: R_jj = R_kk = c,
/// R_kj = s, R_jk = -s (R_ii = 1), so only columns j and k of M change.
template <int j, int k>
EIGEN_ALWAYS_INLINE void postMultiplyCoordinateRotation(Mat3& M, double c, double s) {
  double* mj = M.data() + 3 * j;
  double* mk = M.data() + 3 * k;
  for (int r = 0; r < 3; ++r) {
    const double a = mj[r], b = mk[r];
    mj[r] = c * a + s * b;
    mk[r] = c * b - s * a;
  }
}

EIGEN_ALWAYS_INLINE void Joint::rotateAxes(const double* q, Mat3& M, Vec3* s, const signed char* codes) const {
  const int n = rotationAxes();
  for (int k = 0; k < n; ++k) {
    double sk, ck;
    sinCos(q[k], sk, ck);
    switch (codes ? codes[k] : signedCoordinateAxisCode(axes[k])) {
      case 0:
        s[k] = M.col(0);
        postMultiplyCoordinateRotation<1, 2>(M, ck, sk);
        break;
      case 1:
        s[k] = M.col(1);
        postMultiplyCoordinateRotation<2, 0>(M, ck, sk);
        break;
      case 2:
        s[k] = M.col(2);
        postMultiplyCoordinateRotation<0, 1>(M, ck, sk);
        break;
      case 3:  // -x: R(-e_i, q) = R(e_i, -q)
        s[k] = -M.col(0);
        postMultiplyCoordinateRotation<1, 2>(M, ck, -sk);
        break;
      case 4:
        s[k] = -M.col(1);
        postMultiplyCoordinateRotation<2, 0>(M, ck, -sk);
        break;
      case 5:
        s[k] = -M.col(2);
        postMultiplyCoordinateRotation<0, 1>(M, ck, -sk);
        break;
      default:
        s[k] = M * axes[k];
        M = M * axisAngleRotation(axes[k], ck, sk);
        break;
    }
  }
}

/// SO(3) exponential and logarithm (rotation vector <-> rotation matrix).
Mat3 so3Exp(const Vec3& phi);
Vec3 so3Log(const Mat3& R);

}  // namespace anthrodyn
