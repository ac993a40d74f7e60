// Simulator: per-DOF control over a fixed-step integrator (see simulator.hpp, docs/control.md).
//
// Structure of one step:
//   full state (q, v) --gather--> reduced state (locked DOFs removed)
//   integrator(reduced model) calls evaluate() once per stage:
//       controls -> applied torques / prescribed accelerations -> forward or hybrid dynamics
//   reduced state --scatter--> full state; locked coordinates keep their value, velocity 0.
#include "core/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/algorithms/aba.hpp"
#include "core/algorithms/crba.hpp"
#include "core/algorithms/hybrid.hpp"
#include "core/algorithms/kinematics.hpp"
#include "core/algorithms/momentum.hpp"
#include "core/algorithms/rnea.hpp"
#include "core/control/test_force.hpp"
#include "core/lagrange/lagrange.hpp"

namespace anthrodyn {

const char* accelerationSolverName(AccelerationSolver s) {
  return s == AccelerationSolver::TestForce ? "test-force" : "hybrid";
}

AccelerationSolver accelerationSolverFromName(const std::string& n) {
  if (n == "hybrid") return AccelerationSolver::Hybrid;
  if (n == "test-force") return AccelerationSolver::TestForce;
  throw std::invalid_argument("acceleration solver \"" + n + "\": must be hybrid or test-force");
}

const char* controlModeName(ControlMode m) {
  switch (m) {
    case ControlMode::Free: return "free";
    case ControlMode::Torque: return "torque";
    case ControlMode::Locked: return "locked";
    case ControlMode::Acceleration: return "acceleration";
    case ControlMode::Velocity: return "velocity";
    case ControlMode::Angle: return "angle";
  }
  return "?";
}

ControlMode controlModeFromName(const std::string& n) {
  for (ControlMode m : {ControlMode::Free, ControlMode::Torque, ControlMode::Locked, ControlMode::Acceleration,
                        ControlMode::Velocity, ControlMode::Angle})
    if (n == controlModeName(m)) return m;
  throw std::invalid_argument("control mode \"" + n +
                              "\": must be one of free, torque, locked, acceleration, velocity, angle");
}

namespace {

struct ExternalForceSpec {
  int body;
  Vec3 point_body;
  Vec3 force_world;
};

bool allFinite(const VecX& x, int* first) {
  for (int k = 0; k < x.size(); ++k)
    if (!std::isfinite(x[k])) {
      *first = k;
      return false;
    }
  return true;
}

/// One body of the intermediate "proto" tree: the full tree with partly locked
/// universal/Euler joints split into chains and locked joints turned into welds.
struct Proto {
  int parent = -1;  // proto index
  Joint joint;
  Transform Xtree;
  Inertia I;
  std::vector<int> qidx, vidx;  // full-model q / v indices of this joint's coordinates
  std::string name, jname;
};

/// Rotation of one axis of a universal/Euler joint as a transform (child_X_previous).
Transform axisRotation(const Vec3& a, double angle) {
  return Transform(Eigen::AngleAxisd(angle, a).toRotationMatrix().transpose(), Vec3::Zero());
}

constexpr double kStageTime[4] = {0.0, 0.5, 0.5, 1.0};  // RK4 stage times / dt
constexpr double kTrajectoryH = 1e-4;  // [s] central differences of angle trajectories
// A limit engages when its coordinate is beyond the bound and either moving outward faster
// than kLimitSlackV or beyond by more than kLimitSlackQ (docs/control.md). Without the slack,
// a DOF resting exactly at its bound (the knees and elbows of the neutral human) is pushed
// across it by rounding (1e-19 rad) on every step, engages, finds its constraint torque
// pulling at the rounding level, is released, and the step is solved twice.
constexpr double kLimitSlackQ = 1e-9;  // [rad or m]
constexpr double kLimitSlackV = 1e-6;  // [rad/s or m/s]

}  // namespace

struct Simulator::Impl {
  explicit Impl(Model m) : full(std::move(m)), fdata(full), red(full), rdata(red), rws(red), hws(red) {
    q = full.neutral();
    v = VecX::Zero(full.nv);
    q_reset = q;
    v_reset = v;
    q_prev = q;
    v_prev = v;
    mode.assign(full.nv, ControlMode::Free);
    target = VecX::Zero(full.nv);
    traj.resize(full.nv);
    qdd_out = VecX::Zero(full.nv);
    tau_out = VecX::Zero(full.nv);
    f_out.assign(full.nbodies(), Force::Zero());
    fext_full.assign(full.nbodies(), Force::Zero());
    ensureReduced();
  }

  void ensureReduced() {
    if (dirty) rebuildReduced();
    dirty = false;
    if (solver == AccelerationSolver::TestForce) {
      // Upper bound on the prescribed DOFs of any evaluation: prescribed modes, kept-locked
      // DOFs, and DOFs with a finite limit (which may become active).
      int bound = 0;
      for (int k = 0; k < red.nv; ++k) {
        const ControlMode md = mode[vmap[k]];
        const bool limited = rqidx[k] >= 0 && (std::isfinite(red.lower[k]) || std::isfinite(red.upper[k]));
        bound += (md != ControlMode::Free && md != ControlMode::Torque) || (limits_on && limited);
      }
      if (!tf || tf->capacity() < bound) tf = std::make_unique<TestForceSolver>(red.nv, bound);
    }
  }

  // ---- full model and public state ------------------------------------------------
  Model full;
  mutable Data fdata;  // outputs (energy, momentum, poses, internal forces)
  VecX q, v, q_reset, v_reset;
  double t = 0.0;
  Algorithm alg = Algorithm::ABA;
  IntegratorType integ = IntegratorType::RK4;
  double dt = 1e-3;
  AccelerationSolver solver = AccelerationSolver::Hybrid;
  bool limits_on = true;
  double T_track = 0.05;
  std::vector<ControlMode> mode;
  VecX target;
  std::vector<std::function<double(double)>> traj;
  std::vector<ExternalForceSpec> ext;

  // ---- reduced model (locked DOFs welded) ----------------------------------------
  Model red;
  Data rdata;
  IntegratorWorkspace rws;
  HybridWorkspace hws;
  std::unique_ptr<TestForceSolver> tf;  // only with the test-force solver (nv x m buffers)
  std::unique_ptr<LagrangeDynamics> lag;
  std::vector<int> qmap;   // reduced q index -> full q index
  std::vector<int> vmap;   // reduced v index -> full v index
  std::vector<int> rqidx;  // reduced DOF -> reduced q index of its coordinate, -1 if none
  std::vector<char> keptLocked;  // reduced DOF locked but kept in the state (Lagrange path)
  std::vector<int> rbody;  // full body -> reduced body carrying it
  std::vector<Transform> Xrel;  // fullbody_X_reducedbody (constant while the lock set holds)
  VecX qr, vr, taur, ades, tau_s;
  std::vector<char> presc;
  std::vector<signed char> limit_side;  // +1 upper, -1 lower, 0 none (per reduced DOF)
  ExternalForces fext_r;
  int nlocked = 0;
  bool dirty = true;  // the lock set or the locked values changed: rebuild before stepping
  std::unique_ptr<HybridWorkspace> fhws;  // full-model hybrid workspace for lock impulses

  // ---- outputs of the first evaluation of the last step ----------------------------
  VecX q_prev, v_prev, qdd_out;
  mutable VecX tau_out;
  mutable std::vector<Force> f_out;
  mutable ExternalForces fext_full;
  mutable bool forces_valid = false;
  int m_last = 0;
  int solves_step = 0;  ///< dynamics solves of the step in progress / last step

  // ---------------------------------------------------------------------------------
  /// Build the reduced model for the current lock set (allocates; never inside step).
  /// Locked revolute/prismatic joints and fully locked universal/Euler joints become
  /// welds; welded bodies are merged into their parent (inertia folded in, children
  /// re-attached), so the recursion has fewer bodies. A partly locked universal/Euler
  /// joint becomes a chain of its free axes (revolute, or universal for two adjacent
  /// ones) through massless links, with the locked axis rotations folded into the
  /// placements (ABA); for Lagrange (which needs positive-definite bodies) the joint
  /// is kept whole and its locked DOFs are held by prescribed zero acceleration.
  void rebuildReduced() {
    const int N = full.nbodies();
    const bool split = alg == Algorithm::ABA;
    std::vector<Proto> protos;
    std::vector<int> protoOf(N, -1);
    std::vector<char> keptLockedFull(full.nv, 0);
    nlocked = 0;
    for (int d = 0; d < full.nv; ++d)
      if (mode[d] == ControlMode::Locked) ++nlocked;
    for (int i = 0; i < N; ++i) {
      const Joint& J = full.joints[i];
      const int k0 = full.idx_v[i], q0 = full.idx_q[i];
      const int pp = full.parent[i] < 0 ? -1 : protoOf[full.parent[i]];
      int nl = 0;
      for (int k = 0; k < J.nv; ++k) nl += mode[k0 + k] == ControlMode::Locked;
      Proto pr;
      pr.parent = pp;
      pr.I = full.inertia[i];
      pr.name = full.body_names[i];
      pr.jname = full.joint_names[i];
      if (nl == 0 || (nl < J.nv && !split)) {
        pr.joint = J;
        pr.Xtree = full.Xtree[i];
        for (int k = 0; k < J.nq; ++k) pr.qidx.push_back(q0 + k);
        for (int k = 0; k < J.nv; ++k) {
          pr.vidx.push_back(k0 + k);
          if (mode[k0 + k] == ControlMode::Locked) keptLockedFull[k0 + k] = 1;
        }
      } else if (nl == J.nv) {  // whole joint locked: a weld at the locked configuration
        pr.joint = Joint::fixed();
        pr.Xtree = J.transform(q.data() + q0) * full.Xtree[i];
      } else {  // partly locked universal/Euler joint: chain of the free axes
        Transform pending = full.Xtree[i];
        int parent = pp, link = 0;
        for (int k = 0; k < J.nv;) {
          if (mode[k0 + k] == ControlMode::Locked) {
            pending = axisRotation(J.axes[k], q[q0 + k]) * pending;
            ++k;
            continue;
          }
          const bool pair = k + 1 < J.nv && mode[k0 + k + 1] != ControlMode::Locked;
          Proto c;
          c.parent = parent;
          c.joint = pair ? Joint::universal(J.axes[k], J.axes[k + 1]) : Joint::revolute(J.axes[k]);
          c.Xtree = pending;
          c.name = full.body_names[i] + "#" + std::to_string(link);
          c.jname = full.joint_names[i] + "#" + std::to_string(link);
          for (int j = 0; j < (pair ? 2 : 1); ++j) {
            c.qidx.push_back(q0 + k + j);
            c.vidx.push_back(k0 + k + j);
          }
          protos.push_back(c);
          parent = static_cast<int>(protos.size()) - 1;
          pending = Transform();
          ++link;
          k += pair ? 2 : 1;
        }
        pr.parent = parent;
        pr.joint = Joint::fixed();  // the body itself, welded after the last free axis
        pr.Xtree = pending;
      }
      protos.push_back(pr);
      protoOf[i] = static_cast<int>(protos.size()) - 1;
    }
    // Fold welds into their parents.
    const int P = static_cast<int>(protos.size());
    std::vector<int> rb(P, -1);
    std::vector<Transform> Xr(P);
    std::vector<Proto> rbodies;
    for (int p = 0; p < P; ++p) {
      const Proto& pr = protos[p];
      if (pr.joint.type == JointType::Fixed && pr.parent >= 0) {
        rb[p] = rb[pr.parent];
        Xr[p] = pr.Xtree * Xr[pr.parent];  // proto_X_reducedbody
        Proto& host = rbodies[rb[p]];
        host.I = host.I + pr.I.transformedToParent(Xr[p]);
      } else {
        Proto r = pr;
        r.parent = pr.parent < 0 ? -1 : rb[pr.parent];
        r.Xtree = pr.parent < 0 ? pr.Xtree : pr.Xtree * Xr[pr.parent];
        rbodies.push_back(r);
        rb[p] = static_cast<int>(rbodies.size()) - 1;
        Xr[p] = Transform();
      }
    }
    // Fill the reduced Model's fields directly (valid by construction; Model::addBody's
    // name checks are O(N) each, too slow for 1000-human scenes).
    Model m;
    m.gravity = full.gravity;
    qmap.clear();
    vmap.clear();
    for (size_t b = 0; b < rbodies.size(); ++b) {
      const Proto& r = rbodies[b];
      const int i = static_cast<int>(b);
      m.parent.push_back(r.parent);
      m.joints.push_back(r.joint);
      m.Xtree.push_back(r.Xtree);
      m.inertia.push_back(r.I);
      m.idx_q.push_back(m.nq);
      m.idx_v.push_back(m.nv);
      m.root.push_back(r.parent < 0 ? i : m.root[r.parent]);
      m.body_names.push_back(r.name);
      m.joint_names.push_back(r.jname);
      m.visuals.emplace_back();
      for (int d : r.vidx) {
        m.dof_names.push_back(full.dof_names[d]);
        m.dof_body.push_back(i);
      }
      m.nq += r.joint.nq;
      m.nv += r.joint.nv;
      qmap.insert(qmap.end(), r.qidx.begin(), r.qidx.end());
      vmap.insert(vmap.end(), r.vidx.begin(), r.vidx.end());
    }
    m.lower.resize(m.nv);
    m.upper.resize(m.nv);
    for (int k = 0; k < m.nv; ++k) {
      m.lower[k] = full.lower[vmap[k]];
      m.upper[k] = full.upper[vmap[k]];
    }
    red = std::move(m);
    rbody.assign(N, 0);
    Xrel.assign(N, Transform());
    for (int i = 0; i < N; ++i) {
      rbody[i] = rb[protoOf[i]];
      Xrel[i] = Xr[protoOf[i]];
    }
    rqidx.assign(red.nv, -1);
    keptLocked.assign(red.nv, 0);
    for (int k = 0; k < red.nv; ++k) {
      rqidx[k] = red.qIndexOfDof(k);
      keptLocked[k] = keptLockedFull[vmap[k]];
    }
    rdata = Data(red);
    rws = IntegratorWorkspace(red);
    hws = HybridWorkspace(red);
    tf.reset();
    lag.reset();
    if (alg == Algorithm::Lagrange) lag = std::make_unique<LagrangeDynamics>(red);
    qr = VecX::Zero(red.nq);
    vr = VecX::Zero(red.nv);
    taur = VecX::Zero(red.nv);
    ades = VecX::Zero(red.nv);
    tau_s = VecX::Zero(red.nv);
    presc.assign(red.nv, 0);
    limit_side.assign(red.nv, 0);
    fext_r.assign(red.nbodies(), Force::Zero());
    // Locked DOFs do not move.
    for (int d = 0; d < full.nv; ++d)
      if (mode[d] == ControlMode::Locked) v[d] = 0.0;
    forces_valid = false;
    dirty = false;
  }

  /// Outputs before the first step: the current state at rest, no acceleration.
  void clearOutputs() {
    q_prev = q;
    v_prev = v;
    qdd_out.setZero();
    tau_out.setZero();
    m_last = 0;
    forces_valid = false;
  }

  void gather() {
    for (int k = 0; k < red.nq; ++k) qr[k] = q[qmap[k]];
    for (int k = 0; k < red.nv; ++k) vr[k] = v[vmap[k]];
  }
  void scatter() {
    for (int k = 0; k < red.nq; ++k) q[qmap[k]] = qr[k];
    for (int k = 0; k < red.nv; ++k) v[vmap[k]] = vr[k];
  }

  /// External forces on the reduced bodies, in body coordinates about the body origin.
  void externalForcesReduced(const VecX& qs) {
    for (auto& f : fext_r) f.setZero();
    if (ext.empty()) return;
    forwardKinematics(red, rdata, qs);
    for (const auto& e : ext) {
      const int rb = rbody[e.body];
      const Vec3 p = Xrel[e.body].pointInverse(e.point_body);  // point in the reduced body
      const Vec3 F = rdata.X0[rb].E * e.force_world;
      fext_r[rb] += spatial(p.cross(F), F);
    }
  }

  double trackingT() const { return std::max(T_track, 2.0 * dt); }
  double limitT() const { return 2.0 * dt; }

  [[noreturn]] void fail(const std::string& stage, int reduced_dof) const {
    throw std::runtime_error("step at t = " + std::to_string(t) + ": " + stage + " of DOF \"" +
                             full.dof_names[vmap[reduced_dof]] + "\"; state kept at the last good step");
  }

  /// Solve for accelerations a and generalized forces tau_s (reduced model) with the
  /// current presc / ades / taur. Returns the number of prescribed DOFs.
  int solve(const VecX& qs, const VecX& vs, double ts, VecX& a) {
    ++solves_step;
    int m = 0;
    for (int k = 0; k < red.nv; ++k) m += presc[k] != 0;
    const ExternalForces* fe = ext.empty() ? nullptr : &fext_r;
    if (m == 0) {
      if (lag) {
        lag->releaseAllDofs();
        a = lag->forwardDynamics(red, qs, vs, taur, ts, fe);
      } else {
        a = aba(red, rdata, qs, vs, taur, fe);
      }
      tau_s = taur;
    } else if (solver == AccelerationSolver::Hybrid) {
      if (lag) {  // prescribed DOFs as extra rows of their joints' blocks (lagrange.hpp)
        lag->releaseAllDofs();
        for (int k = 0; k < red.nv; ++k)
          if (presc[k]) lag->prescribeAcceleration(k, ades[k]);
        a = lag->forwardDynamics(red, qs, vs, taur, ts, fe);
        tau_s = lag->jointTorques();
      } else {
        hybridDynamics(red, rdata, hws, qs, vs, taur, ades, presc, fe);
        a = hws.qdd;
        tau_s = hws.tau;
      }
    } else {
      if (lag) {
        lag->releaseAllDofs();
        auto fd = [&](const VecX& tau, VecX& out) { out = lag->forwardDynamics(red, qs, vs, tau, ts, fe); };
        tf->solve(fd, taur, ades, presc);
      } else {
        auto fd = [&](const VecX& tau, VecX& out) { out = aba(red, rdata, qs, vs, tau, fe); };
        tf->solve(fd, taur, ades, presc);
      }
      a = tf->qdd();
      tau_s = tf->tau();
    }
    for (int k = 0; k < red.nv; ++k)
      if (presc[k]) a[k] = ades[k];  // exact by construction (removes rounding drift of locked DOFs)
    return m;
  }

  /// Forward dynamics of the reduced model at one integrator stage (time ts).
  void evaluate(const VecX& qs, const VecX& vs, double ts, bool record, VecX& a) {
    const double T = trackingT(), Tl = limitT();
    for (int k = 0; k < red.nv; ++k) {
      const int d = vmap[k];
      taur[k] = 0.0;
      ades[k] = 0.0;
      presc[k] = 0;
      limit_side[k] = 0;
      switch (mode[d]) {
        case ControlMode::Free: break;
        case ControlMode::Torque: taur[k] = target[d]; break;
        case ControlMode::Locked: presc[k] = 1; break;  // kept-locked DOF (Lagrange path): a = 0
        case ControlMode::Acceleration:
          presc[k] = 1;
          ades[k] = target[d];
          break;
        case ControlMode::Velocity:  // first order: v -> v* with time constant T
          presc[k] = 1;
          ades[k] = (target[d] - vs[k]) / T;
          break;
        case ControlMode::Angle: {  // critically damped: e'' + 2/T e' + e/T^2 = 0
          double qd = target[d], vd = 0.0, add = 0.0;
          if (traj[d]) {
            const double h = kTrajectoryH;
            const double fm = traj[d](ts - h), f0 = traj[d](ts), fp = traj[d](ts + h);
            if (!std::isfinite(fm) || !std::isfinite(f0) || !std::isfinite(fp))
              fail("the angle trajectory gave a non-finite target", k);
            qd = f0;
            vd = (fp - fm) / (2.0 * h);
            add = (fp - 2.0 * f0 + fm) / (h * h);
          }
          presc[k] = 1;
          ades[k] = add + (2.0 / T) * (vd - vs[k]) + (qd - qs[rqidx[k]]) / (T * T);
          break;
        }
      }
      // Range-of-motion limits on force-controlled DOFs (docs/control.md): beyond a
      // bound the DOF is held by a critically damped law towards the bound.
      if (limits_on && !presc[k] && rqidx[k] >= 0) {
        const double x = qs[rqidx[k]];
        if (x > red.upper[k] && (x - red.upper[k] > kLimitSlackQ || vs[k] > kLimitSlackV)) {
          limit_side[k] = 1;
          presc[k] = 1;
          ades[k] = -(2.0 / Tl) * vs[k] - (x - red.upper[k]) / (Tl * Tl);
        } else if (x < red.lower[k] && (red.lower[k] - x > kLimitSlackQ || vs[k] < -kLimitSlackV)) {
          limit_side[k] = -1;
          presc[k] = 1;
          ades[k] = -(2.0 / Tl) * vs[k] - (x - red.lower[k]) / (Tl * Tl);
        }
      }
    }
    externalForcesReduced(qs);
    int m = solve(qs, vs, ts, a);
    // A limit can only push: release the bounds whose constraint torque would pull and
    // solve again (one active-set pass).
    bool released = false;
    for (int k = 0; k < red.nv; ++k) {
      if (!limit_side[k]) continue;
      const double lambda = tau_s[k] - taur[k];
      if ((limit_side[k] > 0 && lambda > 0.0) || (limit_side[k] < 0 && lambda < 0.0)) {
        presc[k] = 0;
        limit_side[k] = 0;
        released = true;
      }
    }
    if (released) m = solve(qs, vs, ts, a);
    int bad = -1;
    if (!allFinite(a, &bad)) fail("dynamics gave a non-finite acceleration", bad);
    if (!allFinite(tau_s, &bad)) fail("dynamics gave a non-finite joint torque", bad);
    if (record) {
      qdd_out.setZero();
      tau_out.setZero();
      for (int k = 0; k < red.nv; ++k) {
        qdd_out[vmap[k]] = a[k];
        tau_out[vmap[k]] = tau_s[k];
      }
      m_last = m;
    }
  }

  void stepOnce() {
    solves_step = 0;
    gather();
    q_prev = q;
    v_prev = v;
    int stage = 0;
    auto fd = [&](const VecX& qs, const VecX& vs, VecX& a) {
      const double ts = t + (integ == IntegratorType::RK4 ? kStageTime[stage & 3] : 0.0) * dt;
      evaluate(qs, vs, ts, stage == 0, a);
      ++stage;
    };
    anthrodyn::step(integ, red, rws, qr, vr, dt, fd);
    int bad = -1;
    if (!allFinite(qr, &bad)) {
      int k = 0;  // the reduced DOF owning this coordinate
      for (int b = 0; b < red.nbodies(); ++b)
        if (bad >= red.idx_q[b] && bad < red.idx_q[b] + red.joints[b].nq)
          k = red.idx_v[b] + std::min(bad - red.idx_q[b], std::max(red.joints[b].nv - 1, 0));
      fail("integration gave a non-finite configuration", k);
    }
    if (!allFinite(vr, &bad)) fail("integration gave a non-finite velocity", bad);
    scatter();
    t += dt;
    forces_valid = false;
  }

  /// Internal forces by RNEA on the full model with the recorded accelerations; also the
  /// holding torques of locked DOFs.
  void computeForces() const {
    if (forces_valid) return;
    for (auto& f : fext_full) f.setZero();
    if (!ext.empty()) {
      forwardKinematics(full, fdata, q_prev);
      for (const auto& e : ext) {
        const Vec3 F = fdata.X0[e.body].E * e.force_world;
        fext_full[e.body] += spatial(e.point_body.cross(F), F);
      }
    }
    rnea(full, fdata, q_prev, v_prev, qdd_out, ext.empty() ? nullptr : &fext_full);
    for (int i = 0; i < full.nbodies(); ++i) f_out[i] = fdata.f[i];
    for (int d = 0; d < full.nv; ++d)
      if (mode[d] == ControlMode::Locked) tau_out[d] = fdata.tau[d];
    forces_valid = true;
  }

  void checkDof(int dof, const char* what) const {
    if (dof < 0 || dof >= full.nv)
      throw std::invalid_argument(std::string(what) + ": DOF index " + std::to_string(dof) + " must be in [0, " +
                                  std::to_string(full.nv - 1) + "]");
  }

  /// Momentum-conserving weld of newly locked DOFs: the locking impulse acts on the
  /// locked DOFs only, M (v+ - v) = G^T lambda with v+_L = 0 (a perfectly plastic internal
  /// impact: total momentum of a free-floating body is unchanged). This is a hybrid
  /// dynamics problem at zero velocity and zero gravity: "accelerations" dv_L = -v_L
  /// prescribed, zero force on the other DOFs; O(N), no dense M.
  void lockImpulse(const std::vector<char>& lockedAfter) {
    bool moving = false;
    for (int d = 0; d < full.nv; ++d) moving |= lockedAfter[d] && v[d] != 0.0;
    if (!moving) return;
    if (!fhws) fhws = std::make_unique<HybridWorkspace>(full);
    const VecX zero = VecX::Zero(full.nv);
    VecX dv(full.nv);
    for (int d = 0; d < full.nv; ++d) dv[d] = lockedAfter[d] ? -v[d] : 0.0;
    const Vec3 g = full.gravity;
    full.gravity.setZero();
    try {
      hybridDynamics(full, fdata, *fhws, q, zero, zero, dv, lockedAfter);
    } catch (...) {
      full.gravity = g;
      throw;
    }
    full.gravity = g;
    v += fhws->qdd;
    for (int d = 0; d < full.nv; ++d)
      if (lockedAfter[d]) v[d] = 0.0;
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
  s.q = q;
  s.full.normalize(s.q);
  s.v = v;
  for (int d = 0; d < s.full.nv; ++d)
    if (s.mode[d] == ControlMode::Locked) s.v[d] = 0.0;  // locked DOFs hold still at the new value
  s.q_reset = s.q;
  s.v_reset = s.v;
  s.t = 0.0;
  s.dirty = true;  // locked values may have changed
  s.clearOutputs();
}

void Simulator::reset() {
  Impl& s = *impl_;
  s.q = s.q_reset;
  s.v = s.v_reset;
  s.t = 0.0;
  for (int d = 0; d < s.full.nv; ++d)
    if (s.mode[d] == ControlMode::Locked) s.v[d] = 0.0;
  s.dirty = true;
  s.clearOutputs();
}

void Simulator::setAlgorithm(Algorithm a) {
  Impl& s = *impl_;
  if (a == s.alg) return;
  const Algorithm old = s.alg;
  s.alg = a;
  try {
    s.rebuildReduced();  // the Lagrange path keeps partly locked joints whole
  } catch (...) {
    s.alg = old;
    s.rebuildReduced();
    throw;
  }
}
Algorithm Simulator::algorithm() const { return impl_->alg; }
void Simulator::setIntegrator(IntegratorType t) { impl_->integ = t; }
IntegratorType Simulator::integrator() const { return impl_->integ; }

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
  impl_->red.gravity = g;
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
  const bool wasLocked = s.mode[dof] == ControlMode::Locked;
  const bool nowLocked = mode == ControlMode::Locked;
  if (nowLocked && !wasLocked && s.v[dof] != 0.0) {  // (a DOF at rest needs no impulse)
    std::vector<char> lockedAfter(s.full.nv, 0);
    for (int d = 0; d < s.full.nv; ++d) lockedAfter[d] = s.mode[d] == ControlMode::Locked;
    lockedAfter[dof] = 1;
    s.lockImpulse(lockedAfter);
  }
  s.mode[dof] = mode;
  s.target[dof] = nowLocked ? 0.0 : target;
  s.traj[dof] = nullptr;
  if (wasLocked != nowLocked) {
    s.dirty = true;  // rebuilt once before the next step (a batch of locks costs one rebuild)
    s.nlocked += nowLocked ? 1 : -1;
    if (nowLocked) s.v[dof] = 0.0;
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
  s.traj[dof] = std::move(angle_of_t);
}

ControlMode Simulator::controlMode(int dof) const {
  impl_->checkDof(dof, "controlMode");
  return impl_->mode[dof];
}
double Simulator::controlTarget(int dof) const {
  impl_->checkDof(dof, "controlTarget");
  if (impl_->traj[dof]) return impl_->traj[dof](impl_->t);  // a trajectory: its value now
  if (impl_->mode[dof] == ControlMode::Locked) return impl_->q[impl_->full.qIndexOfDof(dof)];  // the locked value
  return impl_->target[dof];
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
  s.forces_valid = false;
}

void Simulator::clearExternalForces() {
  impl_->ext.clear();
  impl_->forces_valid = false;
}

void Simulator::step(int n) {
  if (n < 0) throw std::invalid_argument("step: n = " + std::to_string(n) + " must be >= 0");
  impl_->ensureReduced();  // after lock changes: rebuild (allocates) before the steps
  for (int k = 0; k < n; ++k) impl_->stepOnce();
}

const VecX& Simulator::acceleration() const { return impl_->qdd_out; }
const VecX& Simulator::jointTorques() const {
  impl_->computeForces();  // fills the holding torques of locked DOFs
  return impl_->tau_out;
}
const std::vector<Force>& Simulator::jointForces() const {
  impl_->computeForces();
  return impl_->f_out;
}

double Simulator::kineticEnergy() const {
  computeEnergy(impl_->full, impl_->fdata, impl_->q, impl_->v);
  return impl_->fdata.kinetic;
}
double Simulator::potentialEnergy() const {
  computeEnergy(impl_->full, impl_->fdata, impl_->q, impl_->v);
  return impl_->fdata.potential;
}
Force Simulator::momentumWorld() const {
  computeMomentum(impl_->full, impl_->fdata, impl_->q, impl_->v);
  return impl_->fdata.h0;
}
Vec3 Simulator::angularMomentumCom() const {
  computeMomentum(impl_->full, impl_->fdata, impl_->q, impl_->v);
  return impl_->fdata.L_com;
}
Vec3 Simulator::centerOfMass() const {
  computeCenterOfMass(impl_->full, impl_->fdata, impl_->q, impl_->v);
  return impl_->fdata.com;
}

void Simulator::bodyPoses(double* out) const {
  const Impl& s = *impl_;
  forwardKinematics(s.full, s.fdata, s.q);
  worldPoses(s.full, s.fdata, out);
}

void Simulator::summary(StateSummary& out, double* poses) const {
  const Impl& s = *impl_;
  forwardKinematics(s.full, s.fdata, s.q, s.v);
  energyFromKinematics(s.full, s.fdata);
  momentumFromKinematics(s.full, s.fdata);  // (fills the centre of mass too)
  out.kinetic = s.fdata.kinetic;
  out.potential = s.fdata.potential;
  out.momentum = s.fdata.h0;
  out.angular_momentum_com = s.fdata.L_com;
  out.com = s.fdata.com;
  if (poses) worldPoses(s.full, s.fdata, poses);
}

int Simulator::activeDofs() const { return impl_->full.nv - impl_->nlocked; }
int Simulator::prescribedDofs() const { return impl_->m_last; }
int Simulator::dynamicsSolves() const { return impl_->solves_step; }
int Simulator::activeBodies() const {
  impl_->ensureReduced();
  return impl_->red.nbodies();
}

}  // namespace anthrodyn
