// The rigid contact model's step (docs/contact.md "Rigid model"): velocity-level time stepping
// with impulses (Moreau 1988; Stewart & Trinkle 1996; Anitescu & Potra 1997). Per step h, with
// v* = v + h qdd_free the velocity the step would reach without contact (any forward dynamics,
// prescribed DOFs included: their acceleration stays prescribed):
//
//   setup        contact frames [n, t1, t2] (world), the bodies, mu and e per contact, the
//                pre-step contact velocities w- = J v, the warm start (last step's impulses of
//                the same shape pair, re-expressed in the new frames)
//   islands      the contacts' islands (islands.hpp): groups of trees linked by body-body
//                contacts; the solver keeps its contacts island by island (slots)
//   delassus     G = J M^-1 J^T per island block by test impulses through the caller's response,
//                or delassusArticulated: O(N) per column from ABA's (or, with prescribed DOFs,
//                hybrid dynamics') factorisation (delassus.hpp)
//   solve        w0 = J v*, normal targets b_n = max(0, -e w-_n + (w0_n - w-_n)) for an approaching
//                contact (w-_n < 0), 0 otherwise (Newton restitution on the approach, the step's
//                free velocity change kept, so e = 1 adds no energy; e = 0: a plastic impact), projected
//                Gauss-Seidel over the cones (pgs.hpp), island by island -> lambda; v+ = v* + M^-1 J^T lambda
//                is what the caller's forward dynamics gives with lambda / h added as forces
//   projection   drift: the depth predicted after the step, d+ = d - h w+_n, above the slop
//                is removed by a position correction dq = M^-1 J^T mu with G_nn mu >= d+ - slop
//                (the same G, frictionless PGS): a post-step projection (Cline & Pai 2003), no
//                velocity change, so it adds no kinetic energy -- but m g dz of potential energy
//   inherited    depth: at the first rigid step after compliant steps (setup's `inherit`), each
//                contact's depth beyond the slop is the compliant model's deformation, not drift;
//                it is that contact's allowance a (G_nn mu >= d+ - slop - a) while the contact
//                persists (the velocity step never lets a contact approach, so it can only rise
//                out of it), dropped when it opens. Lifting it out would raise the body by it
//                at once: m g dz of potential energy (docs/contact.md "Switching models mid-run")
//
// Buffers are sized by reserve(n) (the caller does it outside the step); a step with more
// contacts than reserved grows them (allocates) once. The island blocks share one buffer of
// (3n)^2 entries: room for the worst case, every contact in one island.
#pragma once

#include <utility>
#include <vector>

#include "core/contact/contact_settings.hpp"
#include "core/contact/contact_stage.hpp"
#include "core/contact/delassus.hpp"
#include "core/contact/ground.hpp"
#include "core/contact/islands.hpp"
#include "core/contact/pgs.hpp"
#include "core/multibody/reduce.hpp"

namespace anthrodyn {

class RigidContactSolver {
 public:
  explicit RigidContactSolver(const Model& reduced);
  /// Room for n contacts (allocates if more than before).
  void reserve(int n);
  int capacity() const { return static_cast<int>(frames_.size()); }

  /// The first n contacts at the state (q, v) of the reduced model r.model, held island by
  /// island (slot s: contact islands().contact(s); one island: their order): frames, points
  /// (fills Contact::point_body / other_point_body), mu, e, w-, the warm start and the depth
  /// allowances. inherit: the depths are not this solver's (a compliant step, or a rebuild mid-run
  /// before it): beyond the slop they become the allowances; the last rigid step is forgotten.
  void setup(const ReducedModel& r, const VecX& q, const VecX& v, std::vector<Contact>& contacts, int n,
             const Ground& g, const ContactSettings& s, bool inherit = false);
  /// G's island blocks by test impulses; response(F, dv) as for delassusTestImpulse (it must
  /// not couple groups of trees: delassusTestImpulseIslands). 3 islands().largest() responses.
  template <class Response>
  void delassus(const Model& model, const VecX& q, Response&& response) {
    delassusTestImpulseIslands(model, kin_, q, frames_, islands_, response, F_, dv_, G_.data());
  }
  /// G's island blocks by the O(N)-per-column articulated-body method; prescribed: the DOFs
  /// whose acceleration is prescribed (nullptr: none).
  void delassusArticulated(const Model& model, const VecX& q, const std::vector<char>* prescribed = nullptr) {
    art_(model, kin_, q, frames_, islands_, G_.data(), prescribed);
  }
  /// The impulses for the free velocity v_free (after setup and delassus). No allocation.
  const PgsStats& solve(const Model& model, const VecX& q, const VecX& v_free, const RigidParams& p);
  /// fext += J^T lambda / h: the impulses as forces over the step (spatial, body coordinates).
  void addImpulseForces(double h, ExternalForces& fext) const;
  /// The contact outputs: normal_force = lambda_n / h, friction = lambda_t / h (world).
  void recordForces(std::vector<Contact>& contacts, double h) const;
  /// Drift: the correction impulses mu as spatial impulses in F (zeroed first); false if no
  /// contact is predicted deeper than p.slop plus its allowance after the step of length h.
  bool projection(const std::vector<Contact>& contacts, double h, const RigidParams& p, ExternalForces& F);
  /// Keep this step's impulses for the next step's warm start.
  void remember(const std::vector<Contact>& contacts);

  int contactCount() const { return n_; }
  /// Over the islands: the most sweeps, the largest residual, converged if all did.
  const PgsStats& stats() const { return stats_; }
  const PgsStats& projectionStats() const { return proj_stats_; }
  /// The islands of the last setup: slot s holds contact islands().contact(s).
  const ContactIslands& islands() const { return islands_; }
  /// Every contact as one island from the next setup on (on = false: the dense whole-scene
  /// problem, as before islands; for comparisons). Default: islands.
  void setIslands(bool on) { islands_on_ = on; }
  /// The impulses [n, t1, t2] per slot (first 3 contactCount() entries) and their frames.
  const VecX& impulses() const { return lambda_; }
  const std::vector<ContactFrame>& frames() const { return frames_; }
  /// Island i's block of the Delassus operator of the last step (3 m_i square).
  Eigen::Map<const MatX> delassusBlock(int i) const {
    const int m = 3 * islands_.size(i);
    return Eigen::Map<const MatX>(G_.data() + islands_.offset(i), m, m);
  }

 private:
  Data kin_;  ///< kinematics of the reduced model
  ArticulatedDelassus art_;
  int n_ = 0;
  std::vector<ContactFrame> frames_;
  ContactIslands islands_;
  bool islands_on_ = true;
  std::vector<int> body_a_, body_b_;  ///< per contact (island search)
  ExternalForces F_;
  VecX dv_, w0_, wminus_, b_, mu_, e_, lambda_, corr_, zeros3_, zeros_, allow_;  ///< per slot
  VecX G_;  ///< the island blocks (islands_.offset), room for (3 capacity())^2
  std::vector<std::pair<int, int>> prev_key_;  ///< (shape, other_shape) of the last step's contacts
  std::vector<Vec3> prev_impulse_;             ///< their impulses, world
  std::vector<double> prev_allow_;             ///< their depth allowances
  int prev_n_ = 0;
  PgsStats stats_, proj_stats_;
};

}  // namespace anthrodyn
