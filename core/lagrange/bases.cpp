// Joint force bases of the Lagrange method: the dual bases F (torques) and T (constraint
// forces) of a joint's motion subspace (docs/lagrange.md sec. 1).
#include "core/lagrange/lagrange.hpp"

namespace anthrodyn {

// Universal and Euler joints: [S S_perp] = blockdiag(A, 1) with A = [s0 s1 s2],
// s2 = s0 x s1 for a universal joint, so the dual basis is blockdiag(A^-T, 1) with the
// cofactor columns A^-T = [s1 x s2, s2 x s0, s0 x s1] / det A: F = the first nv, T = [0; 1]
// and (universal) the third. Writes only these S(q)-dependent entries; the rest of F and T
// keeps the constant values of jointForceBases.
void updateRotationalBases(int nv, const Vec3* s, MatS& F, MatS& T) {
  const Vec3& s0 = s[0];
  const Vec3& s1 = s[1];
  const Vec3 n01 = s0.cross(s1);
  const Vec3 s2 = nv == 3 ? s[2] : n01;
  const double inv_det = 1.0 / s2.dot(n01);  // det A = s2 . (s0 x s1); inf in gimbal lock
  F.block<3, 1>(0, 0) = inv_det * s1.cross(s2);
  F.block<3, 1>(0, 1) = inv_det * s2.cross(s0);
  if (nv == 3)
    F.block<3, 1>(0, 2) = inv_det * n01;
  else
    T.block<3, 1>(0, 3) = inv_det * n01;
}

void updateRotationalBases(const Joint& J, const MatS& S, MatS& F, MatS& T) {
  const Vec3 s[3] = {S.col(0).head<3>(), S.col(1).head<3>(), J.nv == 3 ? Vec3(S.col(2).head<3>()) : Vec3::Zero()};
  updateRotationalBases(J.nv, s, F, T);
}

void rotationalForceBases(int n, const Vec3* sc, MatS& F, MatS& T) {
  F.setZero(6, n);
  T.setZero(6, 6 - n);
  T.block<3, 3>(3, 0).setIdentity();  // the linear directions [0; 1] first (jointForceBases)
  if (n > 1) return updateRotationalBases(n, sc, F, T);
  const Vec3& a = sc[0];  // revolute: F = S, T = [0 b c; 1 0 0] (as jointForceBases)
  const Vec3 b = a.unitOrthogonal(), c = a.cross(b);
  F.block<3, 1>(0, 0) = a;
  T.block<3, 1>(0, 3) = b;
  T.block<3, 1>(0, 4) = c;
}

void jointForceBases(const Joint& J, const MatS& S, MatS& F, MatS& T) {
  const int nv = J.nv;
  F.setZero(6, nv);
  T.setZero(6, 6 - nv);
  // Rotational joints (fixed, revolute, universal, Euler, spherical) put the three linear
  // constraint directions [0; 1] first and the rotational ones [Ta; 0] after: the layout
  // that factor() exploits (the block inverse of sec. 2 of docs/lagrange.md).
  switch (J.type) {
    case JointType::Fixed:
      T.block<3, 3>(3, 0).setIdentity();
      T.block<3, 3>(0, 3).setIdentity();
      return;
    case JointType::Free: F.setIdentity(); return;
    case JointType::Spherical:
      F = S;
      T.bottomRows<3>().setIdentity();
      return;
    case JointType::Revolute:
    case JointType::Prismatic: {
      // S has one unit column; [S S_perp] is orthogonal, so its inverse transpose is itself.
      const bool rev = J.type == JointType::Revolute;
      const Vec3 a = rev ? Vec3(S.col(0).head<3>()) : Vec3(S.col(0).tail<3>());
      const Vec3 b = a.unitOrthogonal(), c = a.cross(b);
      F = S;
      const int o = rev ? 0 : 3;  // rows of the part with the two complement directions
      T.block<3, 3>(3 - o, 0).setIdentity();
      T.block<3, 1>(o, 3) = b;
      T.block<3, 1>(o, 4) = c;
      return;
    }
    case JointType::Universal:
    case JointType::Euler:
      T.block<3, 3>(3, 0).setIdentity();
      updateRotationalBases(J, S, F, T);
      return;
  }
}

}  // namespace anthrodyn
