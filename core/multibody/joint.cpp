#include "core/multibody/joint.hpp"

#include <cmath>
#include <stdexcept>

#include "core/spatial/sincos.hpp"

namespace anthrodyn {

namespace {

constexpr double kPi = 3.14159265358979323846;

using QuatCMap = Eigen::Map<const Quat>;

void storeQuat(const Quat& r, double* out) {
  out[0] = r.x();
  out[1] = r.y();
  out[2] = r.z();
  out[3] = r.w();
}
template <class V>
void storeVec(const V& x, double* out) {
  for (int k = 0; k < x.size(); ++k) out[k] = x[k];
}

Vec3 unitAxis(const Vec3& a, const char* what) {
  const double n = a.norm();
  if (!std::isfinite(n) || n < 1e-12)
    throw std::invalid_argument(std::string(what) + ": axis must be a finite non-zero vector");
  return a / n;
}

Quat randomQuaternion(std::mt19937& rng) {
  // Shoemake's uniform random rotation.
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double u1 = U(rng), u2 = U(rng), u3 = U(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Quat(a * std::cos(2 * kPi * u2), a * std::sin(2 * kPi * u2), b * std::sin(2 * kPi * u3),
              b * std::cos(2 * kPi * u3));
}

/// The unit quaternion of the rotation vector phi, [cos(t/2); sin(t/2) phi / t] with t = |phi|
/// (the SO(3) exponential as a quaternion: no rotation matrix to convert back), and the
/// translation V(phi) nu of the SE(3) exponential from the same half-angle sine and cosine:
/// 1 - cos t = 2 sin^2(t/2), sin t = 2 sin(t/2) cos(t/2), so
///     V nu = nu + a phi x nu + b phi x (phi x nu),  a = (1 - cos t)/t^2,  b = (t - sin t)/t^3
/// (the same series below t^2 = 1e-8).
struct HalfAngleExp {
  Quat dq;
  double a, b;
  explicit HalfAngleExp(const Vec3& phi) {
    const double t2 = phi.squaredNorm();
    if (t2 < 1e-8) {
      dq = Quat(1.0 - t2 / 8.0, 0.0, 0.0, 0.0);
      dq.vec() = (0.5 - t2 / 48.0) * phi;
      a = 0.5 - t2 / 24.0;
      b = 1.0 / 6.0 - t2 / 120.0;
    } else {
      const double t = std::sqrt(t2), sh = std::sin(0.5 * t), ch = std::cos(0.5 * t);
      dq = Quat(ch, 0.0, 0.0, 0.0);
      dq.vec() = (sh / t) * phi;
      a = 2.0 * sh * sh / t2;
      b = (t - 2.0 * sh * ch) / (t2 * t);
    }
  }
  Vec3 translation(const Vec3& phi, const Vec3& nu) const {
    const Vec3 pn = phi.cross(nu);
    return nu + a * pn + b * phi.cross(pn);
  }
};

Mat3 se3Vinv(const Vec3& phi) {
  const double t2 = phi.squaredNorm();
  const Mat3 P = skew(phi);
  double c;  // (1 - t sin t / (2 (1 - cos t))) / t^2
  if (t2 < 1e-6) {
    c = 1.0 / 12.0 + t2 / 720.0;
  } else {
    const double t = std::sqrt(t2);
    c = (1.0 - t * std::sin(t) / (2.0 * (1.0 - std::cos(t)))) / t2;
  }
  return Mat3::Identity() - 0.5 * P + c * P * P;
}

/// P <- P R(a, theta)^T. For a coordinate axis (ax = signedCoordinateAxisCode(a) >= 0) this
/// mixes two columns of P (R about axis i has R_jj = R_kk = c, R_kj = -R_jk = s with j, k the
/// cyclic successors; about -e_i, s changes sign).
inline void postMultiplyRotationTranspose(Mat3& P, const Vec3& a, int ax, double c, double s) {
  if (ax >= 0) {
    if (ax >= 3) s = -s, ax -= 3;
    const int j = (ax + 1) % 3, k = (ax + 2) % 3;
    const Vec3 Pj = P.col(j), Pk = P.col(k);
    P.col(j) = c * Pj - s * Pk;
    P.col(k) = s * Pj + c * Pk;
  } else {
    P = P * axisAngleRotation(a, c, s).transpose();
  }
}

}  // namespace

Mat3 so3Exp(const Vec3& phi) {
  const double t = phi.norm();
  if (t < 1e-12) return Mat3::Identity() + skew(phi);
  return Eigen::AngleAxisd(t, phi / t).toRotationMatrix();
}

Vec3 so3Log(const Mat3& R) {
  Quat q(R);
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Vec3 v = q.vec();
  const double s = v.norm();
  if (s < 1e-10) return 2.0 * v / q.w();  // small angle: 2 v / w (error O(s^3))
  const double angle = 2.0 * std::atan2(s, q.w());
  return angle * v / s;
}

const char* jointTypeName(JointType t) {
  switch (t) {
    case JointType::Fixed: return "fixed";
    case JointType::Revolute: return "revolute";
    case JointType::Prismatic: return "prismatic";
    case JointType::Universal: return "universal";
    case JointType::Euler: return "euler";
    case JointType::Spherical: return "spherical";
    case JointType::Free: return "free";
  }
  return "?";
}

JointType jointTypeFromName(const std::string& name) {
  for (JointType t : {JointType::Fixed, JointType::Revolute, JointType::Prismatic, JointType::Universal,
                      JointType::Euler, JointType::Spherical, JointType::Free})
    if (name == jointTypeName(t)) return t;
  throw std::invalid_argument("joint type \"" + name +
                              "\": must be one of fixed, revolute, prismatic, universal, euler, spherical, free");
}

Joint Joint::fixed() { return Joint{}; }

Joint Joint::revolute(const Vec3& axis) {
  Joint j;
  j.type = JointType::Revolute;
  j.axes[0] = unitAxis(axis, "revolute joint");
  j.nq = j.nv = 1;
  return j;
}

Joint Joint::prismatic(const Vec3& axis) {
  Joint j;
  j.type = JointType::Prismatic;
  j.axes[0] = unitAxis(axis, "prismatic joint");
  j.nq = j.nv = 1;
  return j;
}

Joint Joint::universal(const Vec3& a0, const Vec3& a1) {
  Joint j;
  j.type = JointType::Universal;
  j.axes[0] = unitAxis(a0, "universal joint axis 0");
  j.axes[1] = unitAxis(a1, "universal joint axis 1");
  j.nq = j.nv = 2;
  return j;
}

Joint Joint::euler(const Vec3& a0, const Vec3& a1, const Vec3& a2) {
  Joint j;
  j.type = JointType::Euler;
  j.axes[0] = unitAxis(a0, "euler joint axis 0");
  j.axes[1] = unitAxis(a1, "euler joint axis 1");
  j.axes[2] = unitAxis(a2, "euler joint axis 2");
  j.nq = j.nv = 3;
  return j;
}

Joint Joint::euler(const std::string& seq) {
  auto axis = [&](char c) -> Vec3 {
    switch (c) {
      case 'x': return Vec3::UnitX();
      case 'y': return Vec3::UnitY();
      case 'z': return Vec3::UnitZ();
      default:
        throw std::invalid_argument("euler axis sequence \"" + seq + "\": letters must be x, y or z");
    }
  };
  if (seq.size() != 3) throw std::invalid_argument("euler axis sequence \"" + seq + "\": must have 3 letters");
  return euler(axis(seq[0]), axis(seq[1]), axis(seq[2]));
}

Joint Joint::spherical() {
  Joint j;
  j.type = JointType::Spherical;
  j.nq = 4;
  j.nv = 3;
  return j;
}

Joint Joint::free() {
  Joint j;
  j.type = JointType::Free;
  j.nq = 7;
  j.nv = 6;
  return j;
}

std::string Joint::axisSequence() const {
  std::string s;
  for (int k = 0; k < rotationAxes(); ++k) {
    if (axes[k] == Vec3::UnitX()) s += 'x';
    else if (axes[k] == Vec3::UnitY()) s += 'y';
    else if (axes[k] == Vec3::UnitZ()) s += 'z';
    else return "";
  }
  return s;
}

Transform Joint::transform(const double* q) const {
  switch (type) {
    case JointType::Fixed: return Transform();
    case JointType::Revolute:
      return Transform(Eigen::AngleAxisd(q[0], axes[0]).toRotationMatrix().transpose(), Vec3::Zero());
    case JointType::Prismatic: return Transform(Mat3::Identity(), axes[0] * q[0]);
    case JointType::Universal:
    case JointType::Euler: {
      Mat3 R = Mat3::Identity();
      for (int k = 0; k < nv; ++k) R = R * Eigen::AngleAxisd(q[k], axes[k]).toRotationMatrix();
      return Transform(R.transpose(), Vec3::Zero());
    }
    case JointType::Spherical: {
      const Mat3 R = QuatCMap(q).normalized().toRotationMatrix();
      return Transform(R.transpose(), Vec3::Zero());
    }
    case JointType::Free: {
      const Mat3 R = QuatCMap(q + 3).normalized().toRotationMatrix();
      return Transform(R.transpose(), Vec3(q[0], q[1], q[2]));
    }
  }
  return Transform();
}

void Joint::motion(const double* q, const double* qd, MatS& S, Vec6& cJ) const {
  S.resize(6, nv);
  cJ.setZero();
  switch (type) {
    case JointType::Fixed: return;
    case JointType::Revolute:
      S.col(0) << axes[0], Vec3::Zero();
      return;
    case JointType::Prismatic:
      S.col(0) << Vec3::Zero(), axes[0];
      return;
    case JointType::Universal:
    case JointType::Euler: {
      // s_k = (R_{k+1} ... R_{n-1})^T a_k; the angular velocity in the child frame is
      // sum_k s_k qd_k. Each s_k rotates with the later axes: ds_k/dt = sum_{j>k} qd_j s_k x s_j,
      // so c_J = sum_{k<j} qd_k qd_j (s_k x s_j) (apparent derivative in child coordinates).
      Vec3 s[3];
      Mat3 Rafter = Mat3::Identity();  // R_{k+1} ... R_{n-1}
      for (int k = nv - 1; k >= 0; --k) {
        s[k] = Rafter.transpose() * axes[k];
        Rafter = Eigen::AngleAxisd(q[k], axes[k]).toRotationMatrix() * Rafter;
      }
      Vec3 c = Vec3::Zero();
      for (int k = 0; k < nv; ++k) {
        S.col(k) << s[k], Vec3::Zero();
        for (int j = k + 1; j < nv; ++j) c += qd[k] * qd[j] * s[k].cross(s[j]);
      }
      cJ.head<3>() = c;
      return;
    }
    case JointType::Spherical:
      S.setZero();
      S.topRows<3>().setIdentity();
      return;
    case JointType::Free:
      S.setIdentity();
      return;
  }
}

void Joint::calc(const double* q, const double* qd, Transform& Xj, MatS& S, Vec6& cJ, Motion& vJ) const {
  if (S.cols() != nv) S.resize(6, nv);
  cJ.setZero();
  switch (type) {
    case JointType::Fixed:
      Xj = Transform();
      vJ.setZero();
      return;
    case JointType::Revolute:
    case JointType::Universal:
    case JointType::Euler: {
      // E = R^T = R_{n-1}^T ... R_0^T, built backwards as P_{k-1} = P_k R_k^T from P_{n-1} = 1.
      // Before multiplying by R_k^T, P_k = (R_{k+1} ... R_{n-1})^T, so s_k = P_k a_k is
      // axis k in child coordinates (the same s_k as motion()).
      Mat3 P = Mat3::Identity();
      Vec3 s[3];
      for (int k = nv - 1; k >= 0; --k) {
        const int ax = signedCoordinateAxisCode(axes[k]);
        s[k] = ax >= 3 ? Vec3(-P.col(ax - 3)) : ax >= 0 ? Vec3(P.col(ax)) : Vec3(P * axes[k]);
        double sk, ck;
        sinCos(q[k], sk, ck);
        postMultiplyRotationTranspose(P, axes[k], ax, ck, sk);
      }
      Xj.E = P;
      Xj.r.setZero();
      // Plain stores, column by column: S = [s_k; 0] (Eigen's comma initializer here cost
      // a quarter of the whole joint calculation in callgrind).
      double* Sd = S.data();
      for (int k = 0; k < nv; ++k, Sd += 6) {
        Sd[0] = s[k].x();
        Sd[1] = s[k].y();
        Sd[2] = s[k].z();
        Sd[3] = Sd[4] = Sd[5] = 0.0;
      }
      if (!qd) {
        vJ.setZero();
        return;
      }
      Vec3 w = qd[0] * s[0], c = Vec3::Zero();
      for (int k = 1; k < nv; ++k) w += qd[k] * s[k];
      for (int k = 0; k + 1 < nv; ++k)
        for (int j = k + 1; j < nv; ++j) c += (qd[k] * qd[j]) * s[k].cross(s[j]);  // see motion()
      cJ.head<3>() = c;
      vJ.head<3>() = w;
      vJ.tail<3>().setZero();
      return;
    }
    case JointType::Prismatic:
      Xj.E.setIdentity();
      Xj.r = axes[0] * q[0];
      S.col(0) << Vec3::Zero(), axes[0];
      if (qd)
        vJ << Vec3::Zero(), axes[0] * qd[0];
      else
        vJ.setZero();
      return;
    case JointType::Spherical:
      Xj.E = QuatCMap(q).normalized().toRotationMatrix().transpose();
      Xj.r.setZero();
      S.setZero();
      S.topRows<3>().setIdentity();
      if (qd)
        vJ << qd[0], qd[1], qd[2], 0.0, 0.0, 0.0;
      else
        vJ.setZero();
      return;
    case JointType::Free:
      Xj.E = QuatCMap(q + 3).normalized().toRotationMatrix().transpose();
      Xj.r = Vec3(q[0], q[1], q[2]);
      S.setIdentity();
      if (qd)
        vJ = Eigen::Map<const Vec6>(qd);
      else
        vJ.setZero();
      return;
  }
}

void Joint::integrateQuaternion(const double* q, const double* v, double dt, double* qout) const {
  switch (type) {
    case JointType::Fixed:
    case JointType::Revolute:
    case JointType::Prismatic:
    case JointType::Universal:
    case JointType::Euler:
      return integrate(q, v, dt, qout);  // (integrate's own case, in joint.hpp)
    case JointType::Spherical: {
      const Vec3 phi = Vec3(v[0], v[1], v[2]) * dt;
      Quat r = QuatCMap(q) * HalfAngleExp(phi).dq;
      r.normalize();
      storeQuat(r, qout);
      return;
    }
    case JointType::Free: {
      // SE(3) exponential of the body twist (exact for a constant body twist).
      const Quat q0 = QuatCMap(q + 3);
      const Vec3 phi = Vec3(v[0], v[1], v[2]) * dt;
      const Vec3 nu = Vec3(v[3], v[4], v[5]) * dt;
      const HalfAngleExp e(phi);
      const Vec3 p = Vec3(q[0], q[1], q[2]) + q0 * e.translation(phi, nu);
      Quat r = q0 * e.dq;
      r.normalize();
      qout[0] = p.x();
      qout[1] = p.y();
      qout[2] = p.z();
      storeQuat(r, qout + 3);
      return;
    }
  }
}

void Joint::difference(const double* q0, const double* q1, double* v) const {
  switch (type) {
    case JointType::Fixed: return;
    case JointType::Revolute:
    case JointType::Prismatic:
    case JointType::Universal:
    case JointType::Euler:
      for (int k = 0; k < nq; ++k) v[k] = q1[k] - q0[k];
      return;
    case JointType::Spherical: {
      const Mat3 Rd = (QuatCMap(q0).conjugate() * QuatCMap(q1)).toRotationMatrix();
      storeVec(so3Log(Rd), v);
      return;
    }
    case JointType::Free: {
      const Mat3 R0 = QuatCMap(q0 + 3).toRotationMatrix();
      const Mat3 Rd = (QuatCMap(q0 + 3).conjugate() * QuatCMap(q1 + 3)).toRotationMatrix();
      const Vec3 pd = R0.transpose() * (Vec3(q1[0], q1[1], q1[2]) - Vec3(q0[0], q0[1], q0[2]));
      const Vec3 phi = so3Log(Rd);
      const Vec3 nu = se3Vinv(phi) * pd;
      for (int k = 0; k < 3; ++k) {
        v[k] = phi[k];
        v[3 + k] = nu[k];
      }
      return;
    }
  }
}

void Joint::dexpInv(const double* u, const double* xi, double* out) const {
  switch (type) {
    case JointType::Spherical: {
      const Vec3 uu(u[0], u[1], u[2]), x(xi[0], xi[1], xi[2]);
      const Vec3 ux = uu.cross(x);
      storeVec(Vec3(x + 0.5 * ux + (1.0 / 12.0) * uu.cross(ux)), out);
      return;
    }
    case JointType::Free: {
      const Vec6 uu = Eigen::Map<const Vec6>(u), x = Eigen::Map<const Vec6>(xi);
      const Vec6 ux = crossMotion(uu, x);
      storeVec(Vec6(x + 0.5 * ux + (1.0 / 12.0) * crossMotion(uu, ux)), out);
      return;
    }
    default:
      for (int k = 0; k < nv; ++k) out[k] = xi[k];
      return;
  }
}

void Joint::neutral(double* q) const {
  for (int k = 0; k < nq; ++k) q[k] = 0.0;
  if (type == JointType::Spherical) q[3] = 1.0;
  if (type == JointType::Free) q[6] = 1.0;
}

void Joint::random(std::mt19937& rng, const double* lower, const double* upper, double* q) const {
  auto pick = [&](double lo, double hi, double dlo, double dhi) {
    if (!std::isfinite(lo)) lo = dlo;
    if (!std::isfinite(hi)) hi = dhi;
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  switch (type) {
    case JointType::Fixed: return;
    case JointType::Revolute:
    case JointType::Universal:
    case JointType::Euler:
      for (int k = 0; k < nq; ++k) q[k] = pick(lower[k], upper[k], -kPi, kPi);
      return;
    case JointType::Prismatic: q[0] = pick(lower[0], upper[0], -1.0, 1.0); return;
    case JointType::Spherical: storeQuat(randomQuaternion(rng), q); return;
    case JointType::Free:
      for (int k = 0; k < 3; ++k) q[k] = pick(-1.0, 1.0, -1.0, 1.0);
      storeQuat(randomQuaternion(rng), q + 3);
      return;
  }
}

void Joint::normalize(double* q) const {
  if (type == JointType::Spherical) storeQuat(QuatCMap(q).normalized(), q);
  if (type == JointType::Free) storeQuat(QuatCMap(q + 3).normalized(), q + 3);
}

double Joint::quaternionNormError(const double* q) const {
  if (type == JointType::Spherical) return std::abs(QuatCMap(q).norm() - 1.0);
  if (type == JointType::Free) return std::abs(QuatCMap(q + 3).norm() - 1.0);
  return 0.0;
}

}  // namespace anthrodyn
