// The Delassus operator of the rigid contact model (docs/contact.md "Rigid model"):
//
//     G = J M^-1 J^T      (3 rows per contact: normal, tangent 1, tangent 2)
//
// J maps generalized velocities to the contact-frame velocities of A's material point relative
// to B's (the ground: 0) at each contact, so G lambda is the velocity change at every contact
// caused by the contact impulses lambda (Moreau 1988; Baraff 1994, sec. 5; Stewart & Trinkle
// 1996). Built two ways, cross-checked against the dense J M^-1 J^T of CRBA in the tests:
//
//   delassusTestImpulse   the engine's test-force idea (control/test_force.hpp) with impulses:
//                         a unit impulse along one direction of one contact (a spatial force on
//                         its body, the opposite one on the other body), the velocity change of
//                         every DOF from ANY forward-dynamics response (ABA, CRBA, Lagrange,
//                         hybrid or test-force with prescribed DOFs: the controlled DOFs keep
//                         their acceleration, the free ones respond), then the velocity change
//                         at every contact: column by column.
//   ArticulatedDelassus   O(N) per column from ABA's factorisation: passes 1 and 2 once per
//                         step (IA, U, D of every body, RBDA Table 7.1), then per column only
//                         the impulse propagation: a bias pass along the path to the root with
//                         the unit impulse as the only force, an acceleration pass with zero
//                         velocity and no gravity over the contact bodies and their ancestors
//                         (RBDA sec. 7.3; Mirtich 1996, "impulse-based dynamic simulation",
//                         ch. 4; Kokkevis 2004). With prescribed DOFs the factorisation is
//                         hybrid dynamics' (RBDA sec. 9.2): only the force DOFs are projected
//                         out of IA, so a prescribed joint carries the impulse through rigidly
//                         and its acceleration stays the prescribed one.
//
// Contacts are ContactFrame: the reduced bodies, the point and the three world directions.
// No allocation in either (buffers are the caller's, sized once).
//
// Per island (islands.hpp; the rigid step's route): G is block-diagonal over the contact
// islands, so only each island's (3 m_i)^2 block is built, into one buffer. By test impulses
// the columns of different islands share a response: one impulse per island at once (impulses
// on different groups of trees do not interact), 3 max_i m_i responses instead of 3 n. The
// articulated route factors each group with contacts once and propagates a column only through
// that group's tree, reading only the contacts on that group.
#pragma once

#include <vector>

#include "core/algorithms/kinematics.hpp"
#include "core/contact/islands.hpp"
#include "core/multibody/data.hpp"
#include "core/multibody/forces.hpp"

namespace anthrodyn {

/// One contact as the rigid model sees it (reduced model, world frame).
struct ContactFrame {
  int body_a = -1;            ///< reduced body A (the impulse lambda acts on it)
  int body_b = -1;            ///< reduced body B (gets -lambda), -1 = the ground
  Vec3 point = Vec3::Zero();  ///< world contact point [m]
  Vec3 pa = Vec3::Zero();     ///< the point in A's (reduced) body coordinates
  Vec3 pb = Vec3::Zero();     ///< ... in B's (unused for the ground)
  /// World unit directions, columns: the normal n (from B into A), tangents t1, t2 (n x t1).
  Mat3 dirs = Mat3::Identity();
};

/// Two unit tangents completing the unit normal n to a right-handed frame [n, t1, t2]
/// (deterministic in n, so warm-started impulses keep their meaning from step to step).
Mat3 contactBasis(const Vec3& n);

/// Adds the spatial forces of the world force F at contact c (on A; -F on B) to fext, with the
/// bodies' poses X0 (body_X_world, forwardKinematics).
void addContactForce(const ContactFrame& c, const Vec3& F, const std::vector<Transform>& X0, ExternalForces& fext);

/// dirs^T (v_A - v_B at the contact point) of one contact, from data's velocities.
Vec3 contactVelocity(const Data& data, const ContactFrame& c);

/// w[3k + j] = dirs_k(:, j) . (v_A - v_B at the contact point) for the first n contacts, from
/// data's velocities (forwardKinematics(model, data, q, v)). w: at least 3n entries.
void contactVelocities(const Data& data, const std::vector<ContactFrame>& frames, int n, VecX& w);

/// G (top-left 3n x 3n of a matrix at least that large) by test impulses. response(F, dv):
/// the change dv (nv) of the generalized velocity caused by the impulses F (nbodies spatial
/// impulses, body coordinates) at the current state, e.g. (qdd(fext + s F) - qdd(fext)) / s of
/// any forward dynamics. kin: a workspace of the reduced model, F and dv sized to it; q: the
/// configuration (the contact velocities are read through forwardKinematics(q, dv)).
template <class Response>
void delassusTestImpulse(const Model& model, Data& kin, const VecX& q, const std::vector<ContactFrame>& frames, int n,
                         Response&& response, ExternalForces& F, VecX& dv, VecX& w, MatX& G);

/// The island blocks of G by test impulses (header comment): island i's contacts are the
/// slots frames[islands.start(i) ..) (frames in slot order), its (3 m_i)^2 block goes to
/// G + islands.offset(i) (column-major). response as for delassusTestImpulse; it must not
/// couple different groups of trees (no forward dynamics here does). 3 islands.largest()
/// responses.
template <class Response>
void delassusTestImpulseIslands(const Model& model, Data& kin, const VecX& q, const std::vector<ContactFrame>& frames,
                                const ContactIslands& islands, Response&& response, ExternalForces& F, VecX& dv,
                                double* G);

/// The O(N)-per-column articulated-body Delassus operator (header comment). Sized once
/// (reserve for the island route).
class ArticulatedDelassus {
 public:
  ArticulatedDelassus() = default;
  explicit ArticulatedDelassus(const Model& model);
  /// Room for n contacts (allocates if more than before).
  void reserve(int n);
  /// G (top-left 3n x 3n) at configuration q. prescribed: nullptr = all DOFs free (ABA's
  /// factorisation), else the DOFs whose acceleration is prescribed (hybrid dynamics' factorisation:
  /// they do not respond to the impulses). data: a workspace of `model` (its poses X0 are set by
  /// forwardKinematics(q) here, its scratch holds each group's factorisation in turn).
  void operator()(const Model& model, Data& data, const VecX& q, const std::vector<ContactFrame>& frames, int n,
                  MatX& G, const std::vector<char>* prescribed = nullptr);
  /// The island blocks of G (frames in slot order, blocks at G + islands.offset(i) as for
  /// delassusTestImpulseIslands); otherwise as above. No allocation once reserved.
  void operator()(const Model& model, Data& data, const VecX& q, const std::vector<ContactFrame>& frames,
                  const ContactIslands& islands, double* G, const std::vector<char>* prescribed = nullptr);

 private:
  /// block(s) = {entries, leading dimension, first slot} of the block holding slot s.
  struct Block {
    double* G;
    int ld, first;
  };
  template <class BlockOf>
  void build(const Model& model, Data& data, const VecX& q, const std::vector<ContactFrame>& frames, int n,
             const std::vector<char>* prescribed, BlockOf&& block);
  /// The velocity change of the bodies needed_ of group b.. (scratch B.a, root axes about each
  /// body origin) for the unit world impulse u at world point p on body k of the group.
  void propagate(const Model& model, Data& data, int b, int k, const Vec3& p, const Vec3& u);
  VecX zero_v_, zero_tau_, qdd_;
  std::vector<char> mark_;   ///< per body: a contact body or an ancestor of one (this group)
  std::vector<int> needed_;  ///< those bodies in order
  std::vector<int> group_of_;              ///< per body: its group (Data::groups)
  std::vector<int> side_start_, sides_;    ///< the contact sides (2 slot + side) on each group
  std::vector<Block> slot_block_;          ///< per slot (island route)
};

// ---- template implementation ----------------------------------------------------------

template <class Response>
void delassusTestImpulse(const Model& model, Data& kin, const VecX& q, const std::vector<ContactFrame>& frames, int n,
                         Response&& response, ExternalForces& F, VecX& dv, VecX& w, MatX& G) {
  forwardKinematics(model, kin, q);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < 3; ++j) {
      for (Force& f : F) f.setZero();
      addContactForce(frames[k], frames[k].dirs.col(j), kin.X0, F);  // a unit impulse
      response(static_cast<const ExternalForces&>(F), dv);
      forwardKinematics(model, kin, q, dv);  // the velocity change of every body
      contactVelocities(kin, frames, n, w);
      G.col(3 * k + j).head(3 * n) = w.head(3 * n);
    }
}

template <class Response>
void delassusTestImpulseIslands(const Model& model, Data& kin, const VecX& q, const std::vector<ContactFrame>& frames,
                                const ContactIslands& islands, Response&& response, ExternalForces& F, VecX& dv,
                                double* G) {
  forwardKinematics(model, kin, q);
  for (int p = 0; p < islands.largest(); ++p)  // contact p of every island that has one, at once
    for (int j = 0; j < 3; ++j) {
      for (Force& f : F) f.setZero();
      for (int i = 0; i < islands.count(); ++i)
        if (islands.size(i) > p) {
          const ContactFrame& c = frames[islands.start(i) + p];
          addContactForce(c, c.dirs.col(j), kin.X0, F);
        }
      response(static_cast<const ExternalForces&>(F), dv);
      forwardKinematics(model, kin, q, dv);  // the velocity change of every body
      for (int i = 0; i < islands.count(); ++i) {
        const int m = islands.size(i), s0 = islands.start(i);
        if (m <= p) continue;
        double* col = G + islands.offset(i) + static_cast<std::size_t>(3 * m) * (3 * p + j);
        for (int l = 0; l < m; ++l) Eigen::Map<Vec3>(col + 3 * l) = contactVelocity(kin, frames[s0 + l]);
      }
    }
}

}  // namespace anthrodyn
