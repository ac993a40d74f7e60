#include "core/contact/delassus.hpp"

#include <algorithm>
#include <cmath>

#include "core/algorithms/aba.hpp"
#include "core/algorithms/hybrid.hpp"
#include "core/algorithms/aba_steps.hpp"
#include "core/multibody/dispatch.hpp"

namespace anthrodyn {

Mat3 contactBasis(const Vec3& n) {
  const Vec3 a = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 t1 = (a - a.dot(n) * n).normalized();
  Mat3 out;
  out.col(0) = n;
  out.col(1) = t1;
  out.col(2) = n.cross(t1);
  return out;
}

void addContactForce(const ContactFrame& c, const Vec3& F, const std::vector<Transform>& X0, ExternalForces& fext) {
  fext[c.body_a] += pointForceOnBody(X0[c.body_a], c.pa, F);
  if (c.body_b >= 0) fext[c.body_b] += pointForceOnBody(X0[c.body_b], c.pb, -F);
}

Vec3 contactVelocity(const Data& data, const ContactFrame& c) {
  Vec3 v = bodyPointVelocityWorld(data, c.body_a, c.pa);
  if (c.body_b >= 0) v -= bodyPointVelocityWorld(data, c.body_b, c.pb);
  return c.dirs.transpose() * v;
}

void contactVelocities(const Data& data, const std::vector<ContactFrame>& frames, int n, VecX& w) {
  for (int k = 0; k < n; ++k) w.segment<3>(3 * k) = contactVelocity(data, frames[k]);
}

ArticulatedDelassus::ArticulatedDelassus(const Model& model)
    : zero_v_(VecX::Zero(model.nv)),
      zero_tau_(VecX::Zero(model.nv)),
      qdd_(VecX::Zero(model.nv)),
      mark_(model.nbodies(), 0),
      group_of_(bodyGroups(model)),
      side_start_(treeGroups(model).size(), 0) {
  needed_.reserve(model.nbodies());
}

void ArticulatedDelassus::reserve(int n) {
  if (static_cast<int>(slot_block_.size()) >= n) return;
  sides_.resize(2 * n);
  slot_block_.resize(n);
}

// The impulse response of one group with its factorisation (IA, U, D^-1 of abaFactorGroup or
// hybridFactorGroup) in data.scratch: RBDA Table 7.1 passes 2 and 3 with v = 0, tau = 0, c = 0,
// a0 = 0 and the unit impulse as the only external force, so pA = -f on body k and 0 elsewhere:
//   pass 2  u = -S^T pA,  pa = pA + U D^-1 u  (Ia c = 0),  pA_parent += X^T pa
//   pass 3  a' = X a_parent,  qdd = D^-1 (u - U^T a'),  a = a' + S qdd
// Only the force columns (B.n) are projected: a prescribed DOF passes the whole impulse on and
// does not move (qdd_P = 0; RBDA sec. 9.2). pA is non-zero only on the path from k to the root,
// so pass 2 walks that path alone, carrying one force; pass 3 visits only the bodies the
// contacts need (needed_: the contact bodies and their ancestors, in order), u = 0 off the path.
// B.a is then the velocity change of those bodies per unit impulse (root axes, about its origin).
void ArticulatedDelassus::propagate(const Model& model, Data& data, int b, int k, const Vec3& p, const Vec3& u) {
  ArticulatedBody* W = data.scratch.data();
  for (int i : needed_) std::fill(W[i - b].u, W[i - b].u + 6, 0.0);
  Force pA;
  {
    const Mat3& E = data.X0[model.root[k]].E;  // world -> the tree root's axes
    const Vec3 F = E * u, r = E * (p - data.X0[k].r);
    pA = -spatial(r.cross(F), F);
  }
  for (int i = k; i >= 0; i = model.parent[i]) {  // pass 2 along the path: bias forces only (IA, U, D kept)
    ArticulatedBody& B = W[i - b];
    const int pi = model.parent[i];
    Force pa = pA;
    if (B.n == 0) {
      // welded or every DOF prescribed: the impulse rides on the parent as it is
    } else if (pi < 0 && B.n == 6 && model.joints[i].type == JointType::Free) {
      Eigen::Map<Vec6>(B.u) = -pA;
    } else if (B.ball && B.n == 3) {  // aba_steps.hpp ballBackwardStep with tau = 0, c = 0: t = -n, pa = [0; f + W^T t]
      const Vec3 t = -pA.head<3>();
      Eigen::Map<Vec3>(B.u) = t;
      pa.head<3>().setZero();
      pa.tail<3>() += Eigen::Map<const Mat3>(B.U).transpose() * t;
    } else {
      const int n = B.n;
      double x[6];
      for (int j = 0; j < n; ++j) {
        double s = 0.0;
        for (int r = 0; r < 6; ++r) s -= B.S[6 * j + r] * pA[r];
        B.u[j] = s;
      }
      for (int j = 0; j < n; ++j) {
        double s = 0.0;
        for (int l = 0; l < n; ++l) s += B.Dinv[j + n * l] * B.u[l];
        x[j] = s;
      }
      for (int j = 0; j < n; ++j)
        for (int r = 0; r < 6; ++r) pa[r] += B.U[6 * j + r] * x[j];
    }
    if (pi < 0) break;
    // X^T pa, the translation between the origins (same axes)
    pA.head<3>() = pa.head<3>() + B.d.cross(pa.tail<3>());
    pA.tail<3>() = pa.tail<3>();
  }
  for (int i : needed_) {  // pass 3: zero velocity, no gravity
    ArticulatedBody& B = W[i - b];
    const int pi = model.parent[i];
    B.a = pi < 0 ? Motion::Zero() : detail::shiftedMotion(W[pi - b].a, B.d);
    if (B.n == 0) continue;
    double* qddi = qdd_.data() + model.idx_v[i];  // (the force DOFs' accelerations, unused)
    if (pi < 0 && B.n == 6 && model.joints[i].type == JointType::Free)
      detail::forwardStepFreeRoot(B, qddi);
    else if (B.ball && B.n == 3)
      detail::ballForwardStep(B, qddi);
    else
      withJointSize<1, 2, 3, 4, 5, 6>(B.n, [&](auto N) { detail::forwardStep<decltype(N)::value>(B, qddi); });
  }
}

void ArticulatedDelassus::operator()(const Model& model, Data& data, const VecX& q,
                                     const std::vector<ContactFrame>& frames, int n, MatX& G,
                                     const std::vector<char>* prescribed) {
  G.topLeftCorner(3 * n, 3 * n).setZero();
  const Block whole{G.data(), static_cast<int>(G.rows()), 0};
  build(model, data, q, frames, n, prescribed, [&](int) { return whole; });
}

void ArticulatedDelassus::operator()(const Model& model, Data& data, const VecX& q,
                                     const std::vector<ContactFrame>& frames, const ContactIslands& islands,
                                     double* G, const std::vector<char>* prescribed) {
  const int n = islands.count() > 0 ? islands.start(islands.count()) : 0;
  reserve(n);
  std::fill(G, G + islands.offset(islands.count()), 0.0);
  for (int i = 0; i < islands.count(); ++i)
    for (int s = islands.start(i); s < islands.start(i + 1); ++s)
      slot_block_[s] = Block{G + islands.offset(i), 3 * islands.size(i), islands.start(i)};
  build(model, data, q, frames, n, prescribed, [&](int s) { return slot_block_[s]; });
}

// Per group of trees with contacts: its factorisation once, then per column (a unit impulse on
// one side of one contact of the group) the propagation through the group's tree and the
// velocity change at the group's contact sides. An entry G_lk sums the groups that both
// contacts touch (a contact between two groups: both); contacts on different islands share
// none, so their entry stays 0 (the island route does not store it).
template <class BlockOf>
void ArticulatedDelassus::build(const Model& model, Data& data, const VecX& q, const std::vector<ContactFrame>& frames,
                                int n, const std::vector<char>* prescribed, BlockOf&& block) {
  if (static_cast<int>(sides_.size()) < 2 * n) sides_.resize(2 * n);  // (the dense overload's growth)
  forwardKinematics(model, data, q);
  ArticulatedBody* W = data.scratch.data();
  // the contact sides bucketed by group (counting sort, stable: by slot, A before B)
  const int ng = static_cast<int>(side_start_.size()) - 1;
  std::fill(side_start_.begin(), side_start_.end(), 0);
  for (int k = 0; k < n; ++k)
    for (int body : {frames[k].body_a, frames[k].body_b})
      if (body >= 0) ++side_start_[group_of_[body] + 1];
  for (int g = 0; g < ng; ++g) side_start_[g + 1] += side_start_[g];
  for (int k = 0; k < n; ++k)  // (side_start_[g] runs to the end of group g's bucket here ...)
    for (int side = 0; side < 2; ++side) {
      const int body = side == 0 ? frames[k].body_a : frames[k].body_b;
      if (body >= 0) sides_[side_start_[group_of_[body]]++] = 2 * k + side;
    }
  for (int g = ng; g > 0; --g) side_start_[g] = side_start_[g - 1];  // (... and back to its start)
  side_start_[0] = 0;
  auto sideBody = [&](int code) { return code & 1 ? frames[code >> 1].body_b : frames[code >> 1].body_a; };
  for (int g = 0; g < ng; ++g) {
    const int s0 = side_start_[g], s1 = side_start_[g + 1];
    if (s0 == s1) continue;
    const int b = data.groups[g], e = data.groups[g + 1];
    // the contact bodies of this group and their ancestors, in order (pass 3's bodies)
    std::fill(mark_.begin() + b, mark_.begin() + e, 0);
    for (int c = s0; c < s1; ++c)
      for (int i = sideBody(sides_[c]); i >= 0 && !mark_[i]; i = model.parent[i]) mark_[i] = 1;
    needed_.clear();  // (capacity nbodies, reserved at construction)
    for (int i = b; i < e; ++i)
      if (mark_[i]) needed_.push_back(i);
    if (prescribed)  // once per step
      detail::hybridFactorGroup(model, data, b, e, q, zero_v_, zero_tau_, zero_v_, *prescribed, nullptr,
                                Motion::Zero());
    else
      detail::abaFactorGroup(model, data, b, e, q, zero_v_, zero_tau_, nullptr, Motion::Zero());
    for (int c = s0; c < s1; ++c) {
      const int k = sides_[c] >> 1, body = sideBody(sides_[c]);
      const double sign = sides_[c] & 1 ? -1.0 : 1.0;  // B gets -lambda
      const Block B = block(k);
      for (int j = 0; j < 3; ++j) {
        propagate(model, data, b, body, frames[k].point, sign * frames[k].dirs.col(j));
        double* col = B.G + static_cast<std::size_t>(B.ld) * (3 * (k - B.first) + j);
        for (int cl = s0; cl < s1; ++cl) {  // the velocity change at every contact side on the group
          const int l = sides_[cl] >> 1, bl = sideBody(sides_[cl]);
          const Mat3& E = data.X0[model.root[bl]].E;
          const Motion& a = W[bl - b].a;
          const Vec3 r = E * (frames[l].point - data.X0[bl].r);
          const Vec3 dv = E.transpose() * (a.tail<3>() + a.head<3>().cross(r));
          const double sl = sides_[cl] & 1 ? -1.0 : 1.0;
          Eigen::Map<Vec3>(col + 3 * (l - B.first)).noalias() += sl * (frames[l].dirs.transpose() * dv);
        }
      }
    }
  }
}

}  // namespace anthrodyn
