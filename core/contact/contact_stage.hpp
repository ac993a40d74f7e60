// The contact stage of one dynamics evaluation (docs/contact.md): collide -> compliant forces
// -> external forces. The Simulator calls it with the kinematics (poses and velocities) of its
// reduced model; the forces are added to the ExternalForces every forward-dynamics method,
// the hybrid and the test-force paths take (body coordinates, about the body origin).
//
//   kinematics      poses and velocities of the reduced bodies; with segment contacts off only
//                   of those whose shapes can reach the ground (ground_cull.hpp)
//   placeShapes     the shapes in the world (its full-model body -> the reduced body carrying
//                   it): all with segment contacts on, else the ground shapes not skipped
//   groundContacts  each ground shape against the ground half-space (exact, one contact per
//                   shape; skipped when its bounding sphere is clear of the ground)
//   segmentContacts sweep and prune over the segment shapes' boxes, the pair filter, then the
//                   ellipsoid-ellipsoid narrow phase (one contact per pair)
//   forces          Hunt-Crossley + smooth Coulomb per contact (compliant.hpp), equal and
//                   opposite on the two bodies of a segment contact
//
// Ground culling skips only tests that would find no contact: the contacts and forces are
// those of the unculled stage bit for bit (tests/test_contact_cull.cpp).
//
// Buffers are sized once (constructor): at most one contact per ground shape plus at most
// kPairsPerShape candidate pairs per segment shape; pairs beyond that are counted in
// overflow() and get no force. No allocation in apply().
#pragma once

#include <vector>

#include "core/algorithms/group_forces.hpp"
#include "core/contact/broad_phase.hpp"
#include "core/contact/collision.hpp"
#include "core/contact/contact_settings.hpp"
#include "core/contact/ground.hpp"
#include "core/contact/ground_cull.hpp"
#include "core/contact/pair_filter.hpp"
#include "core/contact/shapes.hpp"
#include "core/multibody/data.hpp"
#include "core/multibody/reduce.hpp"

namespace anthrodyn {

/// One contact (conventions: docs/conventions.md "Contact").
struct Contact {
  int body = -1;               ///< full-model body A the contact acts on
  int other = -1;              ///< full-model body B pushing A, -1 = the ground
  int shape = -1;              ///< A's shape (index into ContactShapes::shapes)
  int other_shape = -1;        ///< B's shape, -1 = the ground
  Vec3 point = Vec3::Zero();   ///< world [m], midway between the two deepest points
  Vec3 point_body = Vec3::Zero();        ///< the same point in A's (full-model) body coordinates
  Vec3 other_point_body = Vec3::Zero();  ///< ... and in B's (unused for the ground)
  Vec3 normal = Vec3::UnitZ(); ///< unit, world, from B (the ground) into A
  double depth = 0.0;          ///< penetration [m], > 0
  double normal_force = 0.0;   ///< f_n [N] >= 0 along normal, on A
  Vec3 friction = Vec3::Zero();  ///< f_t [N], world, on A, perpendicular to normal; B gets -(f_n n + f_t)
  Vec3 force() const { return normal_force * normal + friction; }
};

/// The ground reaction of one foot: the sum of its ground contacts.
struct FootLoad {
  int body = -1;               ///< full-model foot body
  Vec3 force = Vec3::Zero();   ///< total ground force on the foot [N], world
  /// Centre of pressure [m], world: the f_n-weighted mean of the contact points, projected on
  /// the ground plane; the foot's point closest to the ground when it carries no load.
  Vec3 cop = Vec3::Zero();
  int contacts = 0;            ///< ground contacts of the foot
};

class ContactStage : public GroupForceSource {
 public:
  static constexpr int kPairsPerShape = 4;

  ContactStage() = default;
  /// For the reduced model r of `full`; shapes (checked) on full-model bodies; filter over the
  /// same shapes. Allocates.
  /// r, shapes and filter must outlive the stage; filter may be nullptr (no segment contacts).
  ContactStage(const Model& full, const ReducedModel& r, const ContactShapes& shapes, const PairFilter* filter);

  /// Is there anything to collide under these settings?
  bool active(const Ground& g, const ContactSettings& s) const;

  /// The kinematics apply() needs at the reduced state (q, v): the poses into data.X0 and the
  /// world velocities into the stage (worldPoseVelocityStep, world_kinematics.hpp; no other Data
  /// field is written) of every body of the reduced model if all or segment contacts are
  /// on; else only of the bodies whose ground shapes (or descendants') can reach the ground
  /// (GroundCull), plus the feet and their ancestors if record. The other bodies' entries in
  /// data are left as they were. No allocation.
  void kinematics(Data& data, const VecX& q, const VecX& v, const Ground& ground, const ContactSettings& s,
                  bool record, bool all);

  /// Contacts and their compliant forces at the state whose poses and velocities kinematics()
  /// (same state, settings and record) put into `data`; adds the forces to fext
  /// (r.model.nbodies()). record: keep the contacts and foot loads as the outputs (contacts(),
  /// footLoads()). ground: checked (unit normal). No allocation.
  void apply(const Data& data, const Ground& ground, const ContactSettings& s,
             ExternalForces& fext, bool record);

  /// The same contacts, forces and outputs computed inside the solve instead (group_forces.hpp):
  /// the stage is the solve's GroupForceSource, and each group's contacts come from pass 1's
  /// poses, with no kinematics() of its own. Possible for ground contacts only (segment
  /// contacts place every shape before the broad phase) and without other external forces
  /// needing data's poses (the caller's).
  bool inSolve(const Ground& g, const ContactSettings& s) const { return g.enabled && !segmentsOn(s); }
  /// Before such a solve: the settings of its groupForces calls; record as apply's.
  void beginInSolve(const Ground& g, const ContactSettings& s, bool record);
  /// GroupForceSource: group g's ground contacts and their compliant forces (the contacts of
  /// apply, in the same order, to rounding). No allocation.
  void groupForces(int g, GroupPoses& poses) override;
  /// After the solve: with record, the groups' contacts together and the foot loads (apply's
  /// outputs).
  void endInSolve();

  /// The rigid model's half of apply (core/contact/rigid_step.hpp): the contacts at the state in
  /// `data` (forwardKinematics of the reduced model with v, every body) become the recorded
  /// ones, with no force yet (the impulses fill them in, then updateFootLoads). Returns their
  /// count. No allocation.
  int detect(const Data& data, const Ground& ground, const ContactSettings& s);
  std::vector<Contact>& recordedContacts() { return recorded_; }
  /// The foot loads from the recorded contacts' forces.
  void updateFootLoads(const Ground& g) { footLoads(g); }
  /// Ground shapes (at most one contact each).
  int groundShapeCount() const { return static_cast<int>(ground_shapes_.size()); }

  /// The recorded contacts: the first contactCount() entries.
  const std::vector<Contact>& contacts() const { return recorded_; }
  int contactCount() const { return recorded_count_; }
  const std::vector<FootLoad>& footLoads() const { return feet_; }
  /// The most contacts one evaluation can hold.
  int maxContacts() const { return static_cast<int>(scratch_.size()); }
  /// Overlapping candidate pairs of the last evaluation that did not fit (no force).
  long overflow() const { return broad_.overflow(); }
  /// No contacts, no foot loads (a new state).
  void clearRecord();

 private:
  struct Placed {
    int rbody = -1;        ///< reduced body
    Vec3 center;           ///< in the reduced body's coordinates
    Mat3 axes;             ///< in the reduced body's coordinates
    double radius = 0.0;   ///< the largest semi-axis: the shape's bounding sphere about its centre
    bool foot = false;     ///< a ground shape of a foot (footLoads reads its world shape)
    bool sphere = false;   ///< equal semi-axes: its world axes are any rotation (kept the identity)
  };
  bool segmentsOn(const ContactSettings& s) const { return filter_ && (s.self_collision || s.body_collision); }
  void placeShapes(const Data& data);
  void placeShape(const Data& data, int k, const Vec3& centre);
  int collide(const Data& data, const Ground& g, const ContactSettings& s, std::vector<Contact>& out, bool record);
  /// o = shape k's ground contact c (no force yet).
  void setGroundContact(Contact& o, int k, const ContactGeometry& c) const;
  /// Ground contacts of the ground shapes ground_shapes_[s0, s1) into out[n..]; returns the new n.
  int groundContacts(const Data& data, const Ground& g, std::vector<Contact>& out, int n, bool placed, bool record,
                     int s0, int s1);
  /// The ground contacts and their forces group by group, the groups split over data.workers
  /// (each part's contacts first into out from its first ground shape's index, then moved
  /// together: the same contacts in the same order as groundContacts + forces); returns n.
  int groundContactsByGroup(const Data& data, const Ground& g, const ContactSettings& s, std::vector<Contact>& out,
                            bool placed, ExternalForces& fext, bool record);
  int segmentContacts(const ContactSettings& s, std::vector<Contact>& out, int n);
  /// The world velocity of the point p (world) moving with reduced body rbody (kinematics()).
  Vec3 pointVelocity(int rbody, const Vec3& p) const;
  /// The compliant forces of the contacts out[k0, k1), added to fext.
  void forces(const Data& data, const Ground& g, const ContactSettings& s, std::vector<Contact>& out, int k0, int k1,
              ExternalForces& fext, bool record) const;
  void footLoads(const Ground& g);

  const ReducedModel* r_ = nullptr;
  const ContactShapes* shapes_ = nullptr;
  const PairFilter* filter_ = nullptr;
  std::vector<Placed> placed_;      ///< per shape
  GroundCull cull_;                 ///< over the reduced model's ground shapes
  std::vector<WorldShape> world_;   ///< per shape, this evaluation
  /// The ground shapes in the order of their reduced bodies (a body's in shape order): the
  /// order of the ground contacts. The segment shapes in shape order.
  std::vector<int> ground_shapes_, segment_shapes_;
  std::vector<Aabb> boxes_;         ///< per segment shape
  SweepAndPrune broad_;
  std::vector<Contact> scratch_, recorded_;
  int recorded_count_ = 0;
  std::vector<FootLoad> feet_;
  std::vector<int> foot_of_body_;   ///< full nbodies: index into feet_, -1
  std::vector<double> foot_fn_, foot_best_;  ///< per foot: footLoads' normal-force sum, lowest shape
  /// Per group of the reduced model's trees (treeGroups) + 1: the first index of its shapes in
  /// ground_shapes_ (which is in the order of the shapes' reduced bodies).
  std::vector<int> group_shape_;
  std::vector<int> group_count_;    ///< per group: contacts of the last groupForces
  struct BodyRun {
    int rbody, s0, s1;  ///< ground_shapes_[s0, s1) are on the reduced body rbody
    bool foot;          ///< one of them is a foot's
  };
  std::vector<BodyRun> runs_;       ///< in ground_shapes_ order
  std::vector<int> group_run_;      ///< per group + 1: its first run
  const Ground* in_ground_ = nullptr;  ///< beginInSolve's settings
  const ContactSettings* in_settings_ = nullptr;
  bool in_record_ = false;
  static constexpr int kMaxParts = 64;  ///< (Workers' most threads)
  int part_start_[kMaxParts] = {}, part_count_[kMaxParts] = {};  ///< groundContactsByGroup's parts
};

}  // namespace anthrodyn
