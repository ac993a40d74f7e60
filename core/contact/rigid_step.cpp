#include "core/contact/rigid_step.hpp"

#include <algorithm>

#include "core/algorithms/kinematics.hpp"

namespace anthrodyn {

RigidContactSolver::RigidContactSolver(const Model& reduced)
    : kin_(reduced),
      art_(reduced),
      islands_(reduced),
      F_(reduced.nbodies(), Force::Zero()),
      dv_(VecX::Zero(reduced.nv)) {}

void RigidContactSolver::reserve(int n) {
  if (n <= capacity()) return;
  frames_.resize(n);
  for (VecX* x : {&w0_, &wminus_, &lambda_, &corr_, &zeros3_}) x->setZero(3 * n);
  for (VecX* x : {&b_, &mu_, &e_, &zeros_, &allow_}) x->setZero(n);
  G_.setZero(9 * static_cast<Eigen::Index>(n) * n);  // every contact in one island at worst
  body_a_.resize(n);
  body_b_.resize(n);
  islands_.reserve(n);
  art_.reserve(n);
  prev_key_.resize(n);
  prev_impulse_.resize(n);
  prev_allow_.resize(n);
}

void RigidContactSolver::setup(const ReducedModel& r, const VecX& q, const VecX& v, std::vector<Contact>& contacts,
                               int n, const Ground& g, const ContactSettings& s, bool inherit) {
  if (n > capacity()) reserve(std::max(n, 2 * capacity()));  // the one allocation: more contacts than ever before
  n_ = n;
  if (inherit) prev_n_ = 0;  // a rigid phase before the compliant one is another time
  // the islands: the solver's arrays hold the contacts island by island (slot s: contact
  // islands_.contact(s); one island: the contacts' order)
  for (int k = 0; k < n; ++k) {
    body_a_[k] = r.body[contacts[k].body];
    body_b_[k] = contacts[k].other >= 0 ? r.body[contacts[k].other] : -1;
  }
  if (islands_on_)
    islands_.find(body_a_, body_b_, n);
  else
    islands_.single(n);
  forwardKinematics(r.model, kin_, q, v);
  for (int k = 0; k < n; ++k) {  // slot k
    Contact& c = contacts[islands_.contact(k)];
    ContactFrame& f = frames_[k];
    f.body_a = r.body[c.body];
    f.body_b = c.other >= 0 ? r.body[c.other] : -1;
    f.point = c.point;
    f.pa = kin_.X0[f.body_a].point(c.point);
    c.point_body = r.X_body[c.body].point(f.pa);
    if (f.body_b >= 0) {
      f.pb = kin_.X0[f.body_b].point(c.point);
      c.other_point_body = r.X_body[c.other].point(f.pb);
    }
    f.dirs = contactBasis(c.normal);
    const bool ground = c.other_shape < 0;
    mu_[k] = ground ? g.friction : s.friction;
    e_[k] = ground ? g.restitution : 0.0;
    // warm start and allowance: the same shape pair in the last step; after compliant steps
    // the allowance is the compliant deformation beyond the slop
    lambda_.segment<3>(3 * k).setZero();
    allow_[k] = inherit ? std::max(0.0, c.depth - s.rigid.slop) : 0.0;
    for (int j = 0; j < prev_n_; ++j)
      if (prev_key_[j].first == c.shape && prev_key_[j].second == c.other_shape) {
        lambda_.segment<3>(3 * k).noalias() = f.dirs.transpose() * prev_impulse_[j];
        allow_[k] = prev_allow_[j];
        break;
      }
  }
  contactVelocities(kin_, frames_, n, wminus_);
}

const PgsStats& RigidContactSolver::solve(const Model& model, const VecX& q, const VecX& v_free, const RigidParams& p) {
  forwardKinematics(model, kin_, q, v_free);
  contactVelocities(kin_, frames_, n_, w0_);
  for (int k = 0; k < n_; ++k) {
    // Newton's impact law on the approach, the step's own free velocity change kept (rigid_step.hpp):
    // w_n+ >= -e w_n- + (w0_n - w_n-) when approaching, never below 0
    const double wn = wminus_[3 * k];
    b_[k] = wn < 0.0 ? std::max(0.0, w0_[3 * k] - (1.0 + e_[k]) * wn) : 0.0;
  }
  stats_ = PgsStats{0, 0.0, true};  // (no contact: converged in no sweep)
  for (int i = 0; i < islands_.count(); ++i) {  // each island its own problem
    const int s0 = islands_.start(i), m = islands_.size(i);
    combine(stats_, projectedGaussSeidel(delassusBlock(i), w0_.segment(3 * s0, 3 * m), b_.segment(s0, m),
                                         mu_.segment(s0, m), m, p.max_iterations, p.tolerance,
                                         lambda_.segment(3 * s0, 3 * m)));
  }
  return stats_;
}

void RigidContactSolver::addImpulseForces(double h, ExternalForces& fext) const {
  for (int k = 0; k < n_; ++k)
    addContactForce(frames_[k], frames_[k].dirs * (lambda_.segment<3>(3 * k) / h), kin_.X0, fext);
}

void RigidContactSolver::recordForces(std::vector<Contact>& contacts, double h) const {
  for (int k = 0; k < n_; ++k) {
    const Mat3& d = frames_[k].dirs;
    Contact& c = contacts[islands_.contact(k)];
    c.normal_force = lambda_[3 * k] / h;
    c.friction = (lambda_[3 * k + 1] * d.col(1) + lambda_[3 * k + 2] * d.col(2)) / h;
  }
}

bool RigidContactSolver::projection(const std::vector<Contact>& contacts, double h, const RigidParams& p,
                                    ExternalForces& F) {
  proj_stats_ = PgsStats();
  // w+ = G lambda + w0: the contact velocities after the step; d+ = d - h w+_n. Only depth
  // beyond the slop and the contact's allowance is drift. Per island: one with no such depth
  // keeps mu = 0 (what its frictionless PGS would give in one sweep) and is not solved.
  bool any = false;
  for (int i = 0; i < islands_.count(); ++i) {
    const int s0 = islands_.start(i), m = islands_.size(i);
    const Eigen::Map<const MatX> G = delassusBlock(i);
    corr_.segment(3 * s0, 3 * m).setZero();
    bool deeper = false;
    for (int l = 0; l < m; ++l) {
      const int k = s0 + l;
      const double wn = w0_[3 * k] + G.row(3 * l).dot(lambda_.segment(3 * s0, 3 * m));
      b_[k] = contacts[islands_.contact(k)].depth - h * wn - p.slop - allow_[k];
      deeper = deeper || b_[k] > 0.0;
    }
    if (!deeper) continue;
    if (!any) proj_stats_ = PgsStats{0, 0.0, true};
    any = true;
    combine(proj_stats_, projectedGaussSeidel(G, zeros3_.head(3 * m), b_.segment(s0, m), zeros_.head(m), m,
                                              p.max_iterations, p.tolerance, corr_.segment(3 * s0, 3 * m)));
  }
  if (!any) return false;
  for (Force& f : F) f.setZero();
  for (int k = 0; k < n_; ++k) addContactForce(frames_[k], corr_[3 * k] * frames_[k].dirs.col(0), kin_.X0, F);
  return true;
}

void RigidContactSolver::remember(const std::vector<Contact>& contacts) {
  for (int k = 0; k < n_; ++k) {
    const Contact& c = contacts[islands_.contact(k)];
    prev_key_[k] = {c.shape, c.other_shape};
    prev_impulse_[k].noalias() = frames_[k].dirs * lambda_.segment<3>(3 * k);
    prev_allow_[k] = allow_[k];
  }
  prev_n_ = n_;
}

}  // namespace anthrodyn
