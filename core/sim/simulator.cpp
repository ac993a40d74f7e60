// Simulator: per-DOF control over a fixed-step integrator (see simulator.hpp, docs/control.md).
//
// The Simulator orchestrates; every stage is a named function or type of its own:
//   after a change of the lock set (ensureReduced, allocates):
//       reduceModel (locked DOFs welded) and the workspaces sized from it (ReducedStage)
//   one step (stepOnce):
//       gatherState -> integrator (evaluate per stage) -> finite check -> scatterState
//   one dynamics evaluation (evaluate):
//       controlAccelerations -> limits.engage -> external forces on the reduced bodies
//       (applied point forces, then the contact stage: collide -> compliant forces,
//       core/contact/contact_stage.hpp; ground contacts alone under hybrid ABA with DOFs
//       prescribed: inside the solve, from its pass 1) -> prescribed dynamics -> limits.pivot
//       (+ re-solve, until consistent) -> finite check -> record
#include "core/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/algorithms/kinematics.hpp"
#include "core/algorithms/momentum.hpp"
#include "core/control/limits.hpp"
#include "core/control/lock_impulse.hpp"
#include "core/contact/rigid_step.hpp"
#include "core/multibody/reduce.hpp"
#include "core/sim/step_outputs.hpp"
#include "core/spatial/array_ops.hpp"

namespace anthrodyn {

namespace {

constexpr double kStageTime[4] = {0.0, 0.5, 0.5, 1.0};  // RK4 stage times / dt

/// Index of the first non-finite entry of x, or -1.
int firstNonFinite(const VecX& x) {
  // One branch-free pass (array_ops.hpp), and the search for the index only when something is
  // not finite.
  if (allFiniteDoubles(x.data(), static_cast<int>(x.size()))) return -1;
  for (int k = 0; k < x.size(); ++k)
    if (!std::isfinite(x[k])) return k;
  return -1;
}

/// The DOF of `model` that owns configuration coordinate qi (a quaternion's extra
/// coordinate maps to the joint's last DOF).
int dofOfCoordinate(const Model& model, int qi) {
  for (int b = 0; b < model.nbodies(); ++b)
    if (qi >= model.idx_q[b] && qi < model.idx_q[b] + model.joints[b].nq)
      return model.idx_v[b] + std::min(qi - model.idx_q[b], std::max(model.joints[b].nv - 1, 0));
  return 0;
}

/// The reduced model for one lock set and every workspace sized from it.
struct ReducedStage {
  ReducedStage(const Model& full, const std::vector<char>& locked, const VecX& q_full, Algorithm alg,
               const ContactShapes& shapes, const PairFilter* filter)
      // The Lagrange solver needs positive-definite bodies: partly locked joints stay whole.
      : r(reduceModel(full, locked, q_full, alg != Algorithm::Lagrange)),
        ws(r.model),
        dynamics(r.model, alg),
        limits(r.model),
        targets(r.model.nv),
        fext(r.model.nbodies(), Force::Zero()),
        q(VecX::Zero(r.model.nq)),
        v(VecX::Zero(r.model.nv)),
        contact(full, r, shapes, filter),
        rigid(r.model),
        fimp(r.model.nbodies(), Force::Zero()),
        rigid_F(r.model.nbodies(), Force::Zero()),
        a_free(VecX::Zero(r.model.nv)),
        dv(VecX::Zero(r.model.nv)),
        dq(VecX::Zero(r.model.nv)) {}

  ReducedModel r;
  IntegratorWorkspace ws;
  PrescribedDynamics dynamics;
  LimitActiveSet limits;
  DofTargets targets;
  /// Impl::controls_version of the controls `targets` were computed from while they did not
  /// depend on the state (evaluate reuses them), else -1 (none yet, or limits changed them).
  long targets_version = -1;
  ExternalForces fext;
  VecX q, v;  ///< the reduced state being integrated
  ContactStage contact;
  RigidContactSolver rigid;  ///< the rigid model's step (contact/rigid_step.hpp)
  ExternalForces fimp;       ///< rigid: applied forces + test / contact impulses
  ExternalForces rigid_F;    ///< rigid: the drift correction impulses
  VecX a_free, dv, dq;       ///< rigid: the acceleration without contact, a velocity change, the drift correction
};

}  // namespace

/// Contacts the rigid model's buffers are sized for before the first step (rigid_step.hpp
/// reserve): 256 contacts = 768^2 doubles for G's island blocks, 4.7 MB.
constexpr int kRigidReserve = 256;

struct Simulator::Impl {
  explicit Impl(Model m)
      : full(std::move(m)),
        q(full.neutral()),
        v(VecX::Zero(full.nv)),
        controls(full.nv),
        shapes(visualContactShapes(full)),
        out(full) {
    q_reset = q;
    v_reset = v;
    out.clear(q, v);
    ensureReduced();
  }

  // ---- full model, public state, settings ------------------------------------------
  Model full;
  VecX q, v, q_reset, v_reset;
  double t = 0.0;
  Algorithm alg = Algorithm::ABA;
  IntegratorType integ = IntegratorType::RK4;
  double dt = 1e-3;
  AccelerationSolver solver = AccelerationSolver::Hybrid;
  bool limits_on = true;
  double T_track = 0.05;
  Controls controls;
  long controls_version = 0;   // counts the changes of controls (controlsChanged)
  bool controls_static = true;  // stateIndependent(controls)
  std::vector<PointForce> ext;
  int nlocked = 0;
  Ground ground;
  ContactSettings contact;
  ContactShapes shapes;
  std::unique_ptr<PairFilter> filter;  // built when segment contact is first wanted
  std::vector<PointForce> ext_out;     // ext + the recorded contact forces, for the outputs

  // ---- reduced model (locked DOFs welded) ----------------------------------------
  std::unique_ptr<ReducedStage> red;
  bool dirty = true;  // the lock set or the locked values changed: rebuild before stepping
  std::unique_ptr<HybridWorkspace> lock_ws;  // full-model hybrid workspace for lock impulses
  std::unique_ptr<Workers> workers;         // setThreads > 1: the threads of red's Data

  // ---- outputs ----------------------------------------------------------------------
  mutable StepOutputs out;  // the one lazily filled member: internal forces on first access
  int solves_step = 0;      // dynamics solves of the step in progress / last step
  // The next rigid step inherits the contacts' depths beyond the slop as allowances (rigid_step.hpp)
  // instead of lifting them out: after a compliant step (its deformation), and after a rebuild
  // mid-run (the new solver has no memory of the allowances). Not after setState / reset.
  bool inherit_depths = false;
  bool fresh = true;  // no step since the last restart

  // ---------------------------------------------------------------------------------
  /// Rebuild the reduced stage if the lock set changed (allocates; never inside step), and
  /// size the test-force solver for the DOFs that can be prescribed.
  void ensureReduced() {
    if ((contact.self_collision || contact.body_collision) && !filter) {
      filter = std::make_unique<PairFilter>(full, shapes);
      dirty = true;
    }
    if (dirty) rebuild(alg);
    // G's island blocks share a buffer of (3 n)^2 (every contact in one island at worst): room for
    // every ground shape of a few humans, never more than kRigidReserve contacts up front (100
    // humans' 2408 would be 417 MB); a step with more grows it
    if (contact.model == ContactModel::Rigid)
      red->rigid.reserve(std::min(red->contact.groundShapeCount() + 8, kRigidReserve));
    const bool tf = solver == AccelerationSolver::TestForce;
    red->dynamics.setSolver(solver, tf ? maxPrescribedDofs(controls, red->r, limits_on) : 0);
  }
  void rebuild(Algorithm a) {
    red = std::make_unique<ReducedStage>(full, controls.lockedMask(), q, a, shapes, filter.get());
    red->dynamics.data().useWorkers(workers.get());
    inherit_depths = inherit_depths || !fresh;
    dirty = false;
    out.invalidate();  // the holding torques belong to the lock set
  }

  /// A new state at time 0 (setState, reset): locked DOFs hold still at their new value.
  void restart(const VecX& q0, const VecX& v0) {
    q = q0;
    v = v0;
    for (int d = 0; d < full.nv; ++d)
      if (controls.locked(d)) v[d] = 0.0;
    t = 0.0;
    inherit_depths = false;  // a new state: its depths are the rigid model's to lift
    fresh = true;
    dirty = true;  // locked values may have changed
    out.clear(q, v);
    if (red) red->contact.clearRecord();
  }

  double trackingT() const { return std::max(T_track, 2.0 * dt); }
  double limitT() const { return 2.0 * dt; }

  [[noreturn]] void fail(const std::string& stage, int reduced_dof) const {
    throw std::runtime_error("step at t = " + std::to_string(t) + ": " + stage + " of DOF \"" +
                             full.dof_names[red->r.vmap[reduced_dof]] + "\"; state kept at the last good step");
  }
  void checkFinite(const VecX& x, const char* stage) const {
    const int bad = firstNonFinite(x);
    if (bad >= 0) fail(stage, bad);
  }

  /// External forces on the reduced bodies at the state (qs, vs): the applied point forces
  /// and the contact forces; nullptr if there are none. record: the contacts are the outputs.
  /// Ground contacts alone, under the hybrid ABA solve with something prescribed, are computed
  /// inside the solve from its pass 1 instead (contact_stage.hpp inSolve): then source is the
  /// contact stage. (With nothing prescribed the solve is aba's, faster than hybridDynamics by
  /// about what the route saves when few bodies touch.)
  const ExternalForces* reducedExternalForces(const VecX& qs, const VecX& vs, bool record, bool with_contact,
                                              GroupForceSource*& source) {
    ContactStage& cs = red->contact;
    const bool touching = with_contact && cs.active(ground, contact);
    source = nullptr;
    if (record && !touching) cs.clearRecord();
    if (ext.empty() && !touching) return nullptr;
    if (ext.empty() && cs.inSolve(ground, contact) && red->dynamics.takesGroupForces() &&
        red->targets.prescribedCount() > 0) {
      cs.beginInSolve(ground, contact, record);
      source = &cs;
      return nullptr;
    }
    Data& data = red->dynamics.data();
    if (touching)  // the applied forces need every body's pose; the contacts maybe not (ground culling)
      cs.kinematics(data, qs, vs, ground, contact, record, !ext.empty());
    else
      forwardKinematics(red->r.model, data, qs);
    pointForcesOnReducedBodies(red->r, ext, data.X0, red->fext);
    if (touching) cs.apply(data, ground, contact, red->fext, record);
    return &red->fext;
  }

  /// ext and the recorded contact forces as point forces on full-model bodies (the outputs'
  /// RNEA; allocates, outside the step).
  const std::vector<PointForce>& outputForces() {
    ext_out = ext;
    const ContactStage& cs = red->contact;
    for (int k = 0; k < cs.contactCount(); ++k) {
      const Contact& c = cs.contacts()[k];
      ext_out.push_back({c.body, c.point_body, c.force()});
      if (c.other >= 0) ext_out.push_back({c.other, c.other_point_body, -c.force()});
    }
    return ext_out;
  }

  /// One prescribed-dynamics solve with the current targets; returns the prescribed count.
  /// torques = false: the prescribed DOFs' forces are not needed (PrescribedDynamics).
  int solve(const VecX& qs, const VecX& vs, double ts, const ExternalForces* fe, bool torques = true,
            GroupForceSource* source = nullptr) {
    ++solves_step;
    return red->dynamics(red->r.model, qs, vs, red->targets, fe, ts, torques, source);
  }

  /// Forward dynamics of the reduced model at one integrator stage (time ts).
  /// with_contact = false: without the contact stage (the rigid step's free acceleration).
  const ExternalForces* evaluate(const VecX& qs, const VecX& vs, double ts, bool record, VecX& a,
                                 bool with_contact = true) {
    ReducedStage& s = *red;
    // The targets of the controls; the last ones if they hold (stateIndependent) and nothing
    // else wrote into them since: the limits do (engage, pivot).
    if (!(controls_static && s.targets_version == controls_version)) {
      const int bad = controlAccelerations(controls, s.r, qs, vs, ts, trackingT(), s.targets);
      if (bad >= 0) fail("the angle trajectory gave a non-finite target", bad);
      s.targets_version = controls_version;
    }
    if (limits_on) s.targets_version = -1;
    const int candidates = limits_on ? s.limits.engage(s.r.model, qs, vs, limitT(), s.targets) : 0;
    GroupForceSource* source;  // the contacts inside the solve (or nullptr)
    const ExternalForces* fe = reducedExternalForces(qs, vs, record, with_contact, source);
    // The joint forces are outputs of the recorded stage only; a limit's pivot reads its own.
    const bool torques = record || candidates > 0;
    int m = solve(qs, vs, ts, fe, torques, source);
    // A limit can only push, a released one must not leave faster than its law: flip one
    // violator and solve again until none is left (least-index pivoting, limits.hpp; the
    // cap only guards against cycling on rounding).
    for (int p = 0; p < 4 * candidates && s.limits.pivot(s.dynamics.qdd(), s.dynamics.tau(), s.targets); ++p)
      m = solve(qs, vs, ts, fe, true, source);
    if (source) s.contact.endInSolve();
    checkFinite(s.dynamics.qdd(), "dynamics gave a non-finite acceleration");
    // (with nothing prescribed tau is the applied torques, checked where they are set)
    if (torques && m > 0) checkFinite(s.dynamics.tau(), "dynamics gave a non-finite joint torque");
    copyDoubles(s.dynamics.qdd().data(), s.r.model.nv, a.data());  // (a: the integrator's stage, nv)
    if (record) out.record(s.r, a, s.dynamics.tau(), m);
    return fe;
  }

  /// Is this step the rigid model's velocity-level time stepping? (Whatever the integrator:
  /// the rigid step is its own semi-implicit Euler step, docs/contact.md.)
  bool rigidStep() const { return contact.model == ContactModel::Rigid && red->contact.active(ground, contact); }

  /// One step of the rigid contact model (core/contact/rigid_step.hpp, docs/contact.md):
  /// free acceleration -> contacts -> Delassus by test impulses -> PGS -> the dynamics with the
  /// impulses -> v+, q+ (semi-implicit) -> drift projection.
  void stepRigid() {
    ReducedStage& s = *red;
    solves_step = 0;
    gatherState(s.r, q, v, s.q, s.v);
    out.startStep(q, v);
    // free acceleration: controls, limits (their active set then stays for the step), applied forces
    const ExternalForces* fe = evaluate(s.q, s.v, t, false, s.a_free, false);
    auto base = [&](int i) { return fe ? (*fe)[i] : Force::Zero(); };
    // contacts at (q, v)
    Data& data = s.dynamics.data();
    forwardKinematics(s.r.model, data, s.q, s.v);
    ContactStage& cs = s.contact;
    const int n = cs.detect(data, ground, contact);
    RigidContactSolver& rs = s.rigid;
    rs.setup(s.r, s.q, s.v, cs.recordedContacts(), n, ground, contact, inherit_depths);
    inherit_depths = fresh = false;
    // response(F, dv): the velocity change of impulses F, the same dynamics with F added
    const double scale = 1e3 * std::max(1.0, s.a_free.cwiseAbs().maxCoeff());
    auto response = [&](const ExternalForces& F, VecX& dv) {
      for (size_t i = 0; i < s.fimp.size(); ++i) s.fimp[i] = base(static_cast<int>(i)) + scale * F[i];
      solve(s.q, s.v, t, &s.fimp);
      dv = (s.dynamics.qdd() - s.a_free) / scale;
    };
    // G: under ABA O(N) per column from the articulated-body factorisation (hybrid dynamics'
    // with the step's prescribed DOFs: controls and engaged limits); under CRBA and Lagrange by
    // test impulses through the step's own dynamics (the independent route)
    if (alg == Algorithm::ABA)
      rs.delassusArticulated(s.r.model, s.q, s.targets.prescribedCount() > 0 ? &s.targets.prescribed : nullptr);
    else
      rs.delassus(s.r.model, s.q, response);
    s.dv = s.v + dt * s.a_free;  // v*
    rs.solve(s.r.model, s.q, s.dv, contact.rigid);
    // the dynamics with the impulses as forces lambda / h: v+ = v* + M^-1 J^T lambda
    for (size_t i = 0; i < s.fimp.size(); ++i) s.fimp[i] = base(static_cast<int>(i));
    rs.addImpulseForces(dt, s.fimp);
    const int m = solve(s.q, s.v, t, &s.fimp);
    checkFinite(s.dynamics.qdd(), "rigid contact gave a non-finite acceleration");
    checkFinite(s.dynamics.tau(), "rigid contact gave a non-finite joint torque");
    out.record(s.r, s.dynamics.qdd(), s.dynamics.tau(), m);
    rs.recordForces(cs.recordedContacts(), dt);
    cs.updateFootLoads(ground);
    s.dv = dt * s.dynamics.qdd();
    // drift: lift contacts predicted deeper than the slop (no velocity change). Its response is
    // taken at (q, v), where a_free is: at (q+, v+) it would add (qdd_free(q+, v+) -
    // qdd_free(q, v)) / scale to every DOF of the scene (a body far from any deep contact moved).
    const bool lift = rs.projection(cs.recordedContacts(), dt, contact.rigid, s.rigid_F);
    if (lift) response(s.rigid_F, s.dq);
    s.v += s.dv;
    s.r.model.integrate(s.q, s.v, dt, s.q);
    if (lift) s.r.model.integrate(s.q, s.dq, 1.0, s.q);
    rs.remember(cs.recordedContacts());
    const int bad = firstNonFinite(s.q);
    if (bad >= 0) fail("integration gave a non-finite configuration", dofOfCoordinate(s.r.model, bad));
    checkFinite(s.v, "integration gave a non-finite velocity");
    scatterState(s.r, s.q, s.v, q, v);
    t += dt;
  }

  void stepOnce() {
    ReducedStage& s = *red;
    solves_step = 0;
    out.startStep(q, v);
    // With nothing welded the reduced state is the full one: the step integrates q and v in
    // place, and a step that fails puts back the start state `out` keeps. Else it integrates
    // the reduced copy and scatters it back when the step succeeds.
    const bool in_place = s.r.identity;
    if (!in_place) gatherState(s.r, q, v, s.q, s.v);
    VecX& xq = in_place ? q : s.q;
    VecX& xv = in_place ? v : s.v;
    int stage = 0;
    auto fd = [&](const VecX& qs, const VecX& vs, VecX& a) {
      const double ts = t + (integ == IntegratorType::RK4 ? kStageTime[stage & 3] : 0.0) * dt;
      evaluate(qs, vs, ts, stage == 0, a);
      ++stage;
    };
    try {
      anthrodyn::step(integ, s.r.model, s.ws, xq, xv, dt, fd);
      inherit_depths = contact.model == ContactModel::Compliant && s.contact.active(ground, contact);
      fresh = false;
      const int bad = firstNonFinite(xq);
      if (bad >= 0) fail("integration gave a non-finite configuration", dofOfCoordinate(s.r.model, bad));
      checkFinite(xv, "integration gave a non-finite velocity");
    } catch (...) {
      if (in_place) {
        q = out.startQ();
        v = out.startV();
      }
      throw;
    }
    if (!in_place) scatterState(s.r, s.q, s.v, q, v);
    t += dt;
  }

  /// After any change of `controls`.
  void controlsChanged() {
    ++controls_version;
    controls_static = stateIndependent(controls);
  }

  void checkDof(int dof, const char* what) const {
    if (dof < 0 || dof >= full.nv)
      throw std::invalid_argument(std::string(what) + ": DOF index " + std::to_string(dof) + " must be in [0, " +
                                  std::to_string(full.nv - 1) + "]");
  }
};

Simulator::Simulator(Model model) : impl_(std::make_unique<Impl>(std::move(model))) {}
Simulator::~Simulator() = default;

const Model& Simulator::model() const { return impl_->full; }
const VecX& Simulator::q() const { return impl_->q; }
const VecX& Simulator::v() const { return impl_->v; }
double Simulator::time() const { return impl_->t; }

void Simulator::setState(const VecX& q, const VecX& v) {
  Impl& s = *impl_;
  s.full.checkConfiguration(q, "setState: q");
  Model::checkVector(v, s.full.nv, "setState: v");
  VecX qn = q;
  s.full.normalize(qn);
  s.restart(qn, v);
  s.q_reset = s.q;
  s.v_reset = s.v;
}

void Simulator::reset() { impl_->restart(impl_->q_reset, impl_->v_reset); }

void Simulator::setAlgorithm(Algorithm a) {
  Impl& s = *impl_;
  if (a == s.alg) return;
  s.rebuild(a);  // the Lagrange path keeps partly locked joints whole; throws before any change
  s.alg = a;
}
Algorithm Simulator::algorithm() const { return impl_->alg; }
void Simulator::setIntegrator(IntegratorType t) { impl_->integ = t; }
IntegratorType Simulator::integrator() const { return impl_->integ; }

void Simulator::setThreads(int threads) {
  if (threads == this->threads()) return;
  // (Workers checks the count)
  std::unique_ptr<Workers> w = threads == 1 ? nullptr : std::make_unique<Workers>(threads);
  impl_->red->dynamics.data().useWorkers(w.get());
  impl_->workers = std::move(w);
}
int Simulator::threads() const { return impl_->workers ? impl_->workers->threads() : 1; }

void Simulator::setTimeStep(double dt) {
  if (!(dt > 0.0 && dt <= 0.1))
    throw std::invalid_argument("time step dt = " + std::to_string(dt) + " s: must be in (0, 0.1]");
  impl_->dt = dt;
}
double Simulator::timeStep() const { return impl_->dt; }
void Simulator::setAccelerationSolver(AccelerationSolver s) { impl_->solver = s; }
AccelerationSolver Simulator::accelerationSolver() const { return impl_->solver; }

void Simulator::setGravity(const Vec3& g) {
  if (!g.allFinite()) throw std::invalid_argument("gravity: all three components must be finite");
  impl_->full.gravity = g;
  impl_->red->r.model.gravity = g;
}

void Simulator::setLimitsEnabled(bool on) { impl_->limits_on = on; }
bool Simulator::limitsEnabled() const { return impl_->limits_on; }

void Simulator::setTrackingTimeConstant(double T) {
  if (!(T > 0.0 && T <= 10.0))
    throw std::invalid_argument("tracking time constant T = " + std::to_string(T) + " s: must be in (0, 10]");
  impl_->T_track = T;
}
double Simulator::trackingTimeConstant() const { return impl_->T_track; }
double Simulator::limitTimeConstant() const { return impl_->limitT(); }

void Simulator::setControl(int dof, ControlMode mode, double target) {
  Impl& s = *impl_;
  s.checkDof(dof, "setControl");
  if (!std::isfinite(target))
    throw std::invalid_argument("setControl: target of DOF \"" + s.full.dof_names[dof] + "\" = " +
                                std::to_string(target) + ": must be finite");
  if ((mode == ControlMode::Locked || mode == ControlMode::Angle) && !s.full.dofHasCoordinate(dof))
    throw std::invalid_argument("setControl: DOF \"" + s.full.dof_names[dof] + "\" belongs to a " +
                                jointTypeName(s.full.joints[s.full.dof_body[dof]].type) +
                                " joint and has no angle coordinate: modes locked and angle are not allowed");
  const bool wasLocked = s.controls.locked(dof);
  const bool nowLocked = mode == ControlMode::Locked;
  if (nowLocked && !wasLocked && s.v[dof] != 0.0) {  // (a DOF at rest needs no impulse)
    std::vector<char> lockedAfter = s.controls.lockedMask();
    lockedAfter[dof] = 1;
    if (!s.lock_ws) s.lock_ws = std::make_unique<HybridWorkspace>(s.full);
    lockImpulse(s.full, s.out.data(), *s.lock_ws, s.q, s.v, lockedAfter);
  }
  s.controls.mode[dof] = mode;
  s.controls.target[dof] = nowLocked ? 0.0 : target;
  s.controls.trajectory[dof] = nullptr;
  s.controlsChanged();
  if (wasLocked != nowLocked) {
    s.dirty = true;  // rebuilt once before the next step (a batch of locks costs one rebuild)
    s.nlocked += nowLocked ? 1 : -1;
  }
}

void Simulator::setAngleTrajectory(int dof, std::function<double(double)> angle_of_t) {
  Impl& s = *impl_;
  s.checkDof(dof, "setAngleTrajectory");
  if (!angle_of_t) throw std::invalid_argument("setAngleTrajectory: the trajectory function must not be empty");
  const double a0 = angle_of_t(s.t);
  if (!std::isfinite(a0))
    throw std::invalid_argument("setAngleTrajectory: trajectory of DOF \"" + s.full.dof_names[dof] +
                                "\" gives a non-finite angle at t = " + std::to_string(s.t));
  setControl(dof, ControlMode::Angle, a0);  // checks the DOF, unlocks if needed
  s.controls.trajectory[dof] = std::move(angle_of_t);
  s.controlsChanged();
}

ControlMode Simulator::controlMode(int dof) const {
  impl_->checkDof(dof, "controlMode");
  return impl_->controls.mode[dof];
}
double Simulator::controlTarget(int dof) const {
  const Impl& s = *impl_;
  s.checkDof(dof, "controlTarget");
  if (s.controls.trajectory[dof]) return s.controls.trajectory[dof](s.t);  // a trajectory: its value now
  if (s.controls.locked(dof)) return s.q[s.full.qIndexOfDof(dof)];        // the locked value
  return s.controls.target[dof];
}
int Simulator::dofIndex(const std::string& name) const {
  const int k = impl_->full.dofIndex(name);
  if (k < 0) throw std::invalid_argument("DOF \"" + name + "\": no such DOF in the model");
  return k;
}

void Simulator::setExternalForce(int body, const Vec3& point_body, const Vec3& force_world) {
  Impl& s = *impl_;
  if (body < 0 || body >= s.full.nbodies())
    throw std::invalid_argument("setExternalForce: body index " + std::to_string(body) + " must be in [0, " +
                                std::to_string(s.full.nbodies() - 1) + "]");
  if (!point_body.allFinite() || !force_world.allFinite())
    throw std::invalid_argument("setExternalForce: point and force must be finite");
  s.ext.push_back({body, point_body, force_world});
  s.out.invalidate();
}

void Simulator::clearExternalForces() {
  impl_->ext.clear();
  impl_->out.invalidate();
}

void Simulator::step(int n) {
  if (n < 0) throw std::invalid_argument("step: n = " + std::to_string(n) + " must be >= 0");
  impl_->ensureReduced();  // after lock changes: rebuild (allocates) before the steps
  for (int k = 0; k < n; ++k) {
    if (impl_->rigidStep())
      impl_->stepRigid();
    else
      impl_->stepOnce();
  }
}

const VecX& Simulator::acceleration() const { return impl_->out.acceleration(); }
const VecX& Simulator::jointTorques() const {  // with the holding torques of locked DOFs
  Impl& s = *impl_;
  return s.out.jointTorques(s.full, s.controls, s.outputForces());
}
const std::vector<Force>& Simulator::jointForces() const {
  Impl& s = *impl_;
  return s.out.jointForces(s.full, s.controls, s.outputForces());
}

void Simulator::setGround(const Ground& g) { impl_->ground = checkedGround(g); }
const Ground& Simulator::ground() const { return impl_->ground; }
void Simulator::setContactSettings(const ContactSettings& c) {
  checkContactSettings(c);
  impl_->contact = c;
}
const ContactSettings& Simulator::contactSettings() const { return impl_->contact; }
void Simulator::setContactShapes(const ContactShapes& shapes) {
  Impl& s = *impl_;
  checkContactShapes(s.full, shapes);
  s.shapes = shapes;
  s.filter.reset();  // rebuilt from the new shapes when wanted
  s.dirty = true;    // the stage points at the shapes
  s.red->contact = ContactStage();
}
const ContactShapes& Simulator::contactShapes() const { return impl_->shapes; }
const std::vector<Contact>& Simulator::contacts() const { return impl_->red->contact.contacts(); }
int Simulator::contactCount() const { return impl_->red->contact.contactCount(); }
const std::vector<FootLoad>& Simulator::footLoads() const { return impl_->red->contact.footLoads(); }
int Simulator::maxContacts() const {
  impl_->ensureReduced();
  return impl_->red->contact.maxContacts();
}
long Simulator::contactOverflow() const { return impl_->red->contact.overflow(); }
const PgsStats& Simulator::rigidSolverStats() const { return impl_->red->rigid.stats(); }
const PgsStats& Simulator::rigidProjectionStats() const { return impl_->red->rigid.projectionStats(); }

double Simulator::kineticEnergy() const {
  const Impl& s = *impl_;
  computeEnergy(s.full, s.out.data(), s.q, s.v);
  return s.out.data().kinetic;
}
double Simulator::potentialEnergy() const {
  const Impl& s = *impl_;
  computeEnergy(s.full, s.out.data(), s.q, s.v);
  return s.out.data().potential;
}
Force Simulator::momentumWorld() const {
  const Impl& s = *impl_;
  computeMomentum(s.full, s.out.data(), s.q, s.v);
  return s.out.data().h0;
}
Vec3 Simulator::angularMomentumCom() const {
  const Impl& s = *impl_;
  computeMomentum(s.full, s.out.data(), s.q, s.v);
  return s.out.data().L_com;
}
Vec3 Simulator::centerOfMass() const {
  const Impl& s = *impl_;
  computeCenterOfMass(s.full, s.out.data(), s.q, s.v);
  return s.out.data().com;
}

void Simulator::bodyPoses(double* out) const {
  const Impl& s = *impl_;
  forwardKinematics(s.full, s.out.data(), s.q);
  worldPoses(s.full, s.out.data(), out);
}

void Simulator::summary(StateSummary& out, double* poses) const {
  const Impl& s = *impl_;
  Data& d = s.out.data();
  forwardKinematics(s.full, d, s.q, s.v);
  energyFromKinematics(s.full, d);
  momentumFromKinematics(s.full, d);  // (fills the centre of mass too)
  out.kinetic = d.kinetic;
  out.potential = d.potential;
  out.momentum = d.h0;
  out.angular_momentum_com = d.L_com;
  out.com = d.com;
  if (poses) worldPoses(s.full, d, poses);
}

int Simulator::activeDofs() const { return impl_->full.nv - impl_->nlocked; }
int Simulator::prescribedDofs() const { return impl_->out.prescribedDofs(); }
int Simulator::dynamicsSolves() const { return impl_->solves_step; }
int Simulator::activeBodies() const {
  impl_->ensureReduced();
  return impl_->red->r.model.nbodies();
}

}  // namespace anthrodyn
