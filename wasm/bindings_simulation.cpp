// embind bindings of the simulation: a core Scene (core/sim/scene.hpp: humans, their
// ranges, the Simulator) and one-call-per-frame output through a buffer on the Wasm heap.
// API: wasm/anthrodyn.d.ts. This file converts values (wasm/convert.hpp) and calls the
// core; the decisions (what a scene edit carries over, the ranges, the presets) are the
// Scene's.
//
// Per-frame outputs go through frame(): one call fills a preallocated buffer and JS reads it
// through a Float64Array view (frameView(), or HEAPF64 at framePointer()), re-taken every
// frame because memory growth detaches old views.
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/algorithms/forward_dynamics.hpp"
#include "core/contact/contact_settings.hpp"
#include "core/io/model_io.hpp"
#include "core/sim/scenarios.hpp"
#include "core/sim/scene.hpp"
#include "wasm/convert.hpp"

namespace anthrodyn::wasm {
namespace {

/// The page's range of humans (the core allows kMaxSceneHumans): the Scene's limit.
constexpr int kMaxPageHumans = 100;

/// Offsets (in doubles) of every block of the per-frame buffer.
struct FrameLayout {
  int time = 0, kinetic = 1, potential = 2, energy = 3;
  int momentum = 4;     // 6: [angular about world origin (3); linear (3)], world
  int angularMomentumCom = 10;  // 3, world
  int com = 13;         // 3, world
  int activeDofs = 16;  // 1
  int prescribedDofs = 17;  // 1
  int header = 18;
  // contact (docs/contact.md): the count, the feet, then a fixed-capacity contact block
  static constexpr int kContactStride = 12;  // point (3), normal (3), f_n, friction (3), body, other
  static constexpr int kFootStride = 8;      // body, contacts, force (3), cop (3)
  int contactCount = 0, contactOverflow = 0, feet = 0, footCount = 0, contacts = 0, maxContacts = 0;
  int poses = 0, q = 0, v = 0, qdd = 0, tau = 0, jointForces = 0, length = 0;
  void size(int nbodies, int nq, int nv, int nfeet, int max_contacts) {
    contactCount = header;
    contactOverflow = contactCount + 1;
    feet = contactOverflow + 1;
    footCount = nfeet;
    contacts = feet + kFootStride * nfeet;
    maxContacts = max_contacts;
    poses = contacts + kContactStride * max_contacts;
    q = poses + 7 * nbodies;
    v = q + nq;
    qdd = v + nv;
    tau = qdd + nv;
    jointForces = tau + nv;
    length = jointForces + 6 * nbodies;
  }
};

/// The simulation the page drives: a Scene plus the frame buffer.
class WasmSimulation {
 public:
  WasmSimulation() try : scene_(kMaxPageHumans) {
    sized();
  } catch (const std::exception& e) {  // as guarded(): a JavaScript Error, not an abort
    throwJsError(e.what());
  }

  // ---- humans ---------------------------------------------------------------------------
  int humanCount() const { return scene_.humanCount(); }
  val human(const val& index) const { return guarded([&] { return paramsToJs(scene_.human(humanArg(index))); }); }
  /// Replace all humans (states start from the scene's neutral layout).
  void setHumans(const val& list) {
    guarded([&] {
      if (list.isUndefined() || list.isNull() || !list["length"].isNumber())
        throw std::invalid_argument("setHumans: expected an array of human parameter objects, got " + describe(list));
      const int n = list["length"].as<int>();
      std::vector<HumanParams> hs;
      for (int i = 0; i < n; ++i) hs.push_back(paramsFromJs(list[i]).over(HumanParams()));
      edited([&] { scene_.setHumans(hs); });
    });
  }
  /// Append a human (missing fields from the last); the others keep their state and controls.
  int addHuman(const val& params) {
    return guarded([&] {
      const HumanParamsUpdate p = paramsFromJs(params);
      int k = 0;
      edited([&] { k = scene_.addHuman(p); });
      return k;
    });
  }
  void removeHuman(const val& index) {
    guarded([&] { edited([&] { scene_.removeHuman(humanArg(index)); }); });
  }
  /// Rebuild one human with new parameters (a subset of fields may be given); every
  /// human, this one included, keeps its joint state and controls.
  void setHuman(const val& index, const val& params) {
    guarded([&] {
      const int k = humanArg(index);
      const HumanParamsUpdate p = paramsFromJs(params);
      edited([&] { scene_.setHuman(k, p); });
    });
  }
  /// Set the number of humans (1..100): removes from the end or appends copies of the last.
  void setHumanCount(const val& count) {
    guarded([&] {
      const int n = checkedInteger(count, 1, scene_.maxHumans(), "number of humans");
      edited([&] { scene_.setHumanCount(n); });
    });
  }
  /// {firstBody, bodyCount, firstDof, dofCount, firstQ, nq} of one human.
  val humanRange(const val& index) const {
    return guarded([&] {
      const HumanRange& r = scene_.humanRange(humanArg(index));
      val o = val::object();
      o.set("firstBody", r.first_body);
      o.set("bodyCount", r.body_count);
      o.set("firstDof", r.first_dof);
      o.set("dofCount", r.dof_count);
      o.set("firstQ", r.first_q);
      o.set("nq", r.nq);
      return o;
    });
  }
  int humanOfBody(const val& body) const { return guarded([&] { return scene_.humanOfBody(bodyArg(body)); }); }

  // ---- scenario presets -------------------------------------------------------------------
  /// Replace the simulation by a core preset with as many humans as now (Scene::runScenario).
  void runScenario(const std::string& name) {
    guarded([&] { edited([&] { scene_.runScenario(name); }); });
  }
  std::string scenario() const { return scene_.scenario(); }

  // ---- model description ------------------------------------------------------------------
  int nq() const { return model().nq; }
  int nv() const { return model().nv; }
  int nbodies() const { return model().nbodies(); }
  val dofNames() const { return toArray(model().dof_names); }
  val bodyNames() const { return toArray(model().body_names); }
  val jointNames() const { return toArray(model().joint_names); }
  val bodyParents() const { return toArray(model().parent); }
  val dofBodies() const { return toArray(model().dof_body); }
  val dofLower() const { return toFloat64Array(model().lower.data(), model().nv); }
  val dofUpper() const { return toFloat64Array(model().upper.data(), model().nv); }
  val dofQIndex() const { return wasm::dofQIndex(model()); }
  /// First index in q of each body's joint, and its nq.
  val bodyQIndex() const { return toArray(model().idx_q); }
  val bodyNq() const {
    std::vector<int> n(model().nbodies());
    for (int b = 0; b < model().nbodies(); ++b) n[b] = model().joints[b].nq;
    return toArray(n);
  }
  val bodyMasses() const {
    std::vector<double> m(model().nbodies());
    for (int b = 0; b < model().nbodies(); ++b) m[b] = model().inertia[b].m;
    return toArray(m);
  }
  val visuals() const { return wasm::visuals(model()); }
  /// The scene model as the core's JSON model file (core/io/model_io.hpp, docs/model-format.md).
  std::string modelJson() const { return guarded([&] { return writeModelJson(model()); }); }
  int dofIndex(const std::string& name) const { return guarded([&] { return sim().dofIndex(name); }); }

  // ---- state ---------------------------------------------------------------------------
  double time() const { return sim().time(); }
  val q() const { return toFloat64Array(sim().q().data(), model().nq); }
  val v() const { return toFloat64Array(sim().v().data(), model().nv); }
  void setState(const val& q, const val& v) {
    guarded([&] { sim().setState(checkedVector(q, model().nq, "q"), checkedVector(v, model().nv, "v")); });
  }
  void reset() { guarded([&] { sim().reset(); }); }

  // ---- settings ------------------------------------------------------------------------
  void setAlgorithm(const std::string& name) { guarded([&] { sim().setAlgorithm(algorithmFromName(name)); }); }
  std::string algorithm() const { return algorithmName(sim().algorithm()); }
  void setIntegrator(const std::string& name) { guarded([&] { sim().setIntegrator(integratorFromName(name)); }); }
  std::string integrator() const { return integratorName(sim().integrator()); }
  void setTimeStep(const val& dt) { guarded([&] { sim().setTimeStep(checkedNumber(dt, "dt")); }); }
  double timeStep() const { return sim().timeStep(); }
  /// Threads of a step (Simulator::setThreads): more than 1 only in the threaded module
  /// (anthrodyn-mt, a page served with COOP/COEP), up to its preloaded pool + 1.
  void setThreads(const val& n) { guarded([&] { sim().setThreads(checkedInteger(n, 1, 64, "threads")); }); }
  int threads() const { return sim().threads(); }
  static bool threadsAvailable() { return Workers::available(); }
  void setGravity(const val& g) { guarded([&] { sim().setGravity(checkedVec3(g, "gravity")); }); }
  /// The ground half-space on or off (core/contact/ground.hpp; a new scene has it on, the
  /// weightless presets off); its other settings stay.
  void setGroundEnabled(bool on) {
    guarded([&] {
      Ground g = sim().ground();
      g.enabled = on;
      sim().setGround(g);
    });
  }
  bool groundEnabled() const { return sim().ground().enabled; }
  /// {enabled, height, friction, restitution}, any subset: over the current ground, checked
  /// by the core (checkedGround names the field).
  void setGround(const val& o) {
    guarded([&] {
      checkedOptions(o, {"enabled", "height", "friction", "restitution"}, "ground");
      Ground g = sim().ground();
      boolOption(o, "enabled", g.enabled);
      numberOption(o, "height", g.height);
      numberOption(o, "friction", g.friction);
      numberOption(o, "restitution", g.restitution);
      sim().setGround(g);
    });
  }
  val ground() const {
    const Ground& g = sim().ground();
    val o = val::object();
    o.set("enabled", g.enabled);
    o.set("height", g.height);
    o.set("normal", vec3(g.normal));
    o.set("friction", g.friction);
    o.set("restitution", g.restitution);
    return o;
  }
  /// {model, stiffness, exponent, dissipation, transitionVelocity, friction, selfCollision,
  /// bodyCollision}, any subset: over the current settings, checked by the core
  /// (contactModelFromName, checkContactSettings name the field).
  void setContactSettings(const val& o) {
    guarded([&] {
      checkedOptions(o, {"model", "stiffness", "exponent", "dissipation", "transitionVelocity", "friction",
                         "selfCollision", "bodyCollision"},
                     "contact settings");
      ContactSettings c = sim().contactSettings();
      std::string model;
      if (stringOption(o, "model", model)) c.model = contactModelFromName(model);
      numberOption(o, "stiffness", c.compliant.stiffness);
      numberOption(o, "exponent", c.compliant.exponent);
      numberOption(o, "dissipation", c.compliant.dissipation);
      numberOption(o, "transitionVelocity", c.compliant.transition_velocity);
      numberOption(o, "friction", c.friction);
      boolOption(o, "selfCollision", c.self_collision);
      boolOption(o, "bodyCollision", c.body_collision);
      sim().setContactSettings(c);
    });
  }
  val contactSettings() const {
    const ContactSettings& c = sim().contactSettings();
    val o = val::object();
    o.set("model", std::string(contactModelName(c.model)));
    o.set("stiffness", c.compliant.stiffness);
    o.set("exponent", c.compliant.exponent);
    o.set("dissipation", c.compliant.dissipation);
    o.set("transitionVelocity", c.compliant.transition_velocity);
    o.set("friction", c.friction);
    o.set("selfCollision", c.self_collision);
    o.set("bodyCollision", c.body_collision);
    return o;
  }
  int contactCount() const { return sim().contactCount(); }
  int maxContacts() const { return sim().maxContacts(); }
  double contactOverflow() const { return static_cast<double>(sim().contactOverflow()); }
  /// The contacts of the last step as objects (a query; the page reads the frame):
  /// [{body, other, point, normal, depth, normalForce, friction}].
  val contacts() const {
    const Simulator& s = sim();
    val a = val::array();
    for (int i = 0; i < s.contactCount(); ++i) {
      const Contact& c = s.contacts()[i];
      val o = val::object();
      o.set("body", c.body);
      o.set("other", c.other);
      o.set("point", vec3(c.point));
      o.set("normal", vec3(c.normal));
      o.set("depth", c.depth);
      o.set("normalForce", c.normal_force);
      o.set("friction", vec3(c.friction));
      a.set(i, o);
    }
    return a;
  }
  /// Per foot: [{body, force, cop, contacts}] of the last step (empty before the first).
  val footLoads() const {
    val a = val::array();
    const std::vector<FootLoad>& loads = sim().footLoads();
    for (size_t f = 0; f < loads.size(); ++f) {
      val o = val::object();
      o.set("body", loads[f].body);
      o.set("force", vec3(loads[f].force));
      o.set("cop", vec3(loads[f].cop));
      o.set("contacts", loads[f].contacts);
      a.set(f, o);
    }
    return a;
  }
  /// Full-model foot bodies whose loads the frame carries (ContactShapes::feet, in order).
  val footBodies() const { return toArray(sim().contactShapes().feet); }
  void setLimitsEnabled(bool on) { guarded([&] { sim().setLimitsEnabled(on); }); }
  bool limitsEnabled() const { return sim().limitsEnabled(); }
  /// Time constant [s] of the velocity/angle tracking laws, (0, 10].
  void setTrackingTimeConstant(const val& T) {
    guarded([&] { sim().setTrackingTimeConstant(checkedNumber(T, "tracking time constant")); });
  }
  double trackingTimeConstant() const { return sim().trackingTimeConstant(); }
  /// "hybrid" or "test-force": how acceleration targets are met.
  void setAccelerationSolver(const std::string& name) {
    guarded([&] { sim().setAccelerationSolver(accelerationSolverFromName(name)); });
  }
  std::string accelerationSolver() const { return accelerationSolverName(sim().accelerationSolver()); }

  // ---- controls ---------------------------------------------------------------------------
  void setControl(const val& dof, const std::string& mode, const val& target) {
    guarded([&] {
      const int d = dofArg(dof);
      const ControlMode m = controlModeFromName(mode);
      const double t = target.isUndefined() ? 0.0 : checkedNumber(target, "control target");
      sim().setControl(d, m, t);
    });
  }
  std::string controlMode(const val& dof) const {
    return guarded([&] { return std::string(controlModeName(sim().controlMode(dofArg(dof)))); });
  }
  double controlTarget(const val& dof) const { return guarded([&] { return sim().controlTarget(dofArg(dof)); }); }
  /// Weld a DOF at its current value.
  void lock(const val& dof) { guarded([&] { sim().setControl(dofArg(dof), ControlMode::Locked); }); }
  /// Release a locked DOF (mode becomes free).
  void unlock(const val& dof) {
    guarded([&] {
      const int d = dofArg(dof);
      if (sim().controlMode(d) == ControlMode::Locked) sim().setControl(d, ControlMode::Free);
    });
  }
  bool isLocked(const val& dof) const {
    return guarded([&] { return sim().controlMode(dofArg(dof)) == ControlMode::Locked; });
  }
  /// Every DOF's mode as a string array (one call for the joint panel).
  val controlModes() const {
    val a = val::array();
    for (int d = 0; d < model().nv; ++d) a.set(d, std::string(controlModeName(sim().controlMode(d))));
    return a;
  }
  /// Every DOF's controlTarget in one Float64Array (a copy).
  val controlTargets() const {
    return guarded([&] {
      VecX t(model().nv);
      for (int d = 0; d < model().nv; ++d) t[d] = sim().controlTarget(d);
      return toFloat64Array(t.data(), model().nv);
    });
  }
  int activeDofs() const { return sim().activeDofs(); }
  int prescribedDofs() const { return sim().prescribedDofs(); }
  int activeBodies() const { return sim().activeBodies(); }

  // ---- external forces ---------------------------------------------------------------------
  /// Force (world, N) at a point in body coordinates (m); replaces nothing, adds to the set.
  void setExternalForce(const val& body, const val& point_body, const val& force_world) {
    guarded([&] {
      const int b = bodyArg(body);
      const Vec3 p = checkedVec3(point_body, "point (body frame)");
      sim().setExternalForce(b, p, checkedVec3(force_world, "force (world frame)"));
    });
  }
  void clearExternalForces() { guarded([&] { sim().clearExternalForces(); }); }
  /// World position and velocity of a body point at the current state: [px, py, pz, vx, vy, vz].
  val bodyPoint(const val& body, const val& point_body) {
    return guarded([&] {
      const int b = bodyArg(body);
      Vec3 x, xd;
      scene_.bodyPoint(b, checkedVec3(point_body, "point (body frame)"), x, xd);
      const double out[6] = {x[0], x[1], x[2], xd[0], xd[1], xd[2]};
      return toFloat64Array(out, 6);
    });
  }

  // ---- stepping --------------------------------------------------------------------------
  void step(const val& n) {
    guarded([&] {
      const int k = checkedInteger(n, 0, 1000000, "step count");
      if (k > 0) sim().step(k);
    });
  }

  // ---- outputs ----------------------------------------------------------------------------
  /// Fill the frame buffer with the current outputs; returns its byte address on the heap.
  int frame() {
    return guarded([&] {
      const Simulator& s = sim();
      const Model& m = model();
      double* F = frame_.data();
      StateSummary sum;
      s.summary(sum, F + layout_.poses);  // one kinematics pass for all of these and the poses
      F[layout_.time] = s.time();
      F[layout_.kinetic] = sum.kinetic;
      F[layout_.potential] = sum.potential;
      F[layout_.energy] = sum.kinetic + sum.potential;
      for (int i = 0; i < 6; ++i) F[layout_.momentum + i] = sum.momentum[i];
      for (int i = 0; i < 3; ++i) {
        F[layout_.angularMomentumCom + i] = sum.angular_momentum_com[i];
        F[layout_.com + i] = sum.com[i];
      }
      F[layout_.activeDofs] = s.activeDofs();
      F[layout_.prescribedDofs] = s.prescribedDofs();
      std::copy(s.q().data(), s.q().data() + m.nq, F + layout_.q);
      std::copy(s.v().data(), s.v().data() + m.nv, F + layout_.v);
      const VecX& a = s.acceleration();
      const VecX& tau = s.jointTorques();
      for (int i = 0; i < m.nv; ++i) {  // before the first step the outputs are empty: zeros
        F[layout_.qdd + i] = i < a.size() ? a[i] : 0.0;
        F[layout_.tau + i] = i < tau.size() ? tau[i] : 0.0;
      }
      const std::vector<Force>& jf = s.jointForces();
      for (int b = 0; b < m.nbodies(); ++b)
        for (int k = 0; k < 6; ++k)
          F[layout_.jointForces + 6 * b + k] = b < static_cast<int>(jf.size()) ? jf[b][k] : 0.0;
      contactsToFrame(F);
      return static_cast<int>(reinterpret_cast<uintptr_t>(F));
    });
  }
  int framePointer() const { return static_cast<int>(reinterpret_cast<uintptr_t>(frame_.data())); }
  /// A Float64Array over the frame buffer (no copy). Take it again after every call that can
  /// grow memory (any step, rebuild or frame()).
  val frameView() const { return val(emscripten::typed_memory_view(frame_.size(), frame_.data())); }
  val frameLayout() const {
    val o = val::object();
    o.set("time", layout_.time);
    o.set("kinetic", layout_.kinetic);
    o.set("potential", layout_.potential);
    o.set("energy", layout_.energy);
    o.set("momentum", layout_.momentum);
    o.set("angularMomentumCom", layout_.angularMomentumCom);
    o.set("com", layout_.com);
    o.set("activeDofs", layout_.activeDofs);
    o.set("prescribedDofs", layout_.prescribedDofs);
    o.set("poses", layout_.poses);
    o.set("q", layout_.q);
    o.set("v", layout_.v);
    o.set("qdd", layout_.qdd);
    o.set("tau", layout_.tau);
    o.set("jointForces", layout_.jointForces);
    o.set("contactCount", layout_.contactCount);
    o.set("contactOverflow", layout_.contactOverflow);
    o.set("feet", layout_.feet);
    o.set("footCount", layout_.footCount);
    o.set("footStride", FrameLayout::kFootStride);
    o.set("contacts", layout_.contacts);
    o.set("contactStride", FrameLayout::kContactStride);
    o.set("maxContacts", layout_.maxContacts);
    o.set("length", layout_.length);
    return o;
  }

  /// Stateless forward dynamics on the current model: qdd for (q, v, tau) by a core method
  /// (algorithmNames(): "aba", "crba", "lagrange"). For cross-checks.
  val forwardDynamics(const val& q, const val& v, const val& tau, const std::string& method) {
    return guarded([&] {
      const Model& m = model();
      const VecX qq = checkedVector(q, m.nq, "q");
      m.checkConfiguration(qq, "q");
      const VecX vv = checkedVector(v, m.nv, "v");
      const VecX tt = checkedVector(tau, m.nv, "tau");
      Model::checkVector(vv, m.nv, "v");
      Model::checkVector(tt, m.nv, "tau");
      ForwardDynamics fd(m, algorithmFromName(method));
      const VecX& a = fd(m, qq, vv, tt);
      return toFloat64Array(a.data(), m.nv);
    });
  }

 private:
  Simulator& sim() { return scene_.simulator(); }
  const Simulator& sim() const { return scene_.simulator(); }
  const Model& model() const { return scene_.model(); }

  int humanArg(const val& index) const { return checkedIndex(index, scene_.humanCount(), "human index"); }
  int bodyArg(const val& body) const { return checkedIndex(body, model().nbodies(), "body index"); }
  int dofArg(const val& dof) const {
    if (dof.isString()) return sim().dofIndex(dof.as<std::string>());
    return checkedIndex(dof, model().nv, "DOF index");
  }

  /// Run a scene edit, then size the frame buffer for the new model.
  template <class F>
  void edited(F&& edit) {
    edit();
    sized();
  }
  void sized() {
    layout_.size(model().nbodies(), model().nq, model().nv, static_cast<int>(sim().contactShapes().feet.size()),
                 sim().maxContacts());
    frame_.assign(layout_.length, 0.0);
  }

  /// The recorded contacts and foot loads (Simulator::contacts(), footLoads()) into the frame.
  void contactsToFrame(double* F) const {
    const Simulator& s = sim();
    const int n = std::min(s.contactCount(), layout_.maxContacts);
    F[layout_.contactCount] = n;
    F[layout_.contactOverflow] = static_cast<double>(s.contactOverflow());
    for (int i = 0; i < n; ++i) {
      const Contact& c = s.contacts()[i];
      double* o = F + layout_.contacts + FrameLayout::kContactStride * i;
      for (int k = 0; k < 3; ++k) {
        o[k] = c.point[k];
        o[3 + k] = c.normal[k];
        o[7 + k] = c.friction[k];
      }
      o[6] = c.normal_force;
      o[10] = c.body;
      o[11] = c.other;
    }
    const std::vector<int>& feet = s.contactShapes().feet;
    const std::vector<FootLoad>& loads = s.footLoads();
    for (int f = 0; f < layout_.footCount; ++f) {
      double* o = F + layout_.feet + FrameLayout::kFootStride * f;
      const bool have = f < static_cast<int>(loads.size());  // before the first step: none, zeros
      o[0] = feet[f];
      o[1] = have ? loads[f].contacts : 0;
      for (int k = 0; k < 3; ++k) {
        o[2 + k] = have ? loads[f].force[k] : 0.0;
        o[5 + k] = have ? loads[f].cop[k] : 0.0;
      }
    }
  }

  Scene scene_;
  FrameLayout layout_;
  std::vector<double> frame_;
};

val scenarioNamesJs() { return toArray(scenarioNames()); }
std::string scenarioDescriptionJs(const std::string& name) {
  return guarded([&] { return scenarioDescription(name); });
}
double scenarioDurationJs(const std::string& name) {
  return guarded([&] { return scenarioDuration(name); });
}
val populationNamesJs() { return toArray(populationNames()); }
val contactModelNamesJs() { return toArray(contactModelNames()); }

}  // namespace
}  // namespace anthrodyn::wasm

EMSCRIPTEN_BINDINGS(anthrodyn_simulation) {
  using anthrodyn::wasm::WasmSimulation;
  using namespace emscripten;
  function("scenarioNames", &anthrodyn::wasm::scenarioNamesJs);
  function("populationNames", &anthrodyn::wasm::populationNamesJs);
  function("contactModelNames", &anthrodyn::wasm::contactModelNamesJs);
  function("scenarioDescription", &anthrodyn::wasm::scenarioDescriptionJs);
  function("scenarioDuration", &anthrodyn::wasm::scenarioDurationJs);
  class_<WasmSimulation>("Simulation")
      .constructor<>()
      .function("humanCount", &WasmSimulation::humanCount)
      .function("human", &WasmSimulation::human)
      .function("setHumans", &WasmSimulation::setHumans)
      .function("addHuman", &WasmSimulation::addHuman)
      .function("removeHuman", &WasmSimulation::removeHuman)
      .function("setHuman", &WasmSimulation::setHuman)
      .function("setHumanCount", &WasmSimulation::setHumanCount)
      .function("humanRange", &WasmSimulation::humanRange)
      .function("humanOfBody", &WasmSimulation::humanOfBody)
      .function("runScenario", &WasmSimulation::runScenario)
      .function("scenario", &WasmSimulation::scenario)
      .function("nq", &WasmSimulation::nq)
      .function("nv", &WasmSimulation::nv)
      .function("nbodies", &WasmSimulation::nbodies)
      .function("dofNames", &WasmSimulation::dofNames)
      .function("bodyNames", &WasmSimulation::bodyNames)
      .function("jointNames", &WasmSimulation::jointNames)
      .function("bodyParents", &WasmSimulation::bodyParents)
      .function("dofBodies", &WasmSimulation::dofBodies)
      .function("dofLower", &WasmSimulation::dofLower)
      .function("dofUpper", &WasmSimulation::dofUpper)
      .function("dofQIndex", &WasmSimulation::dofQIndex)
      .function("bodyQIndex", &WasmSimulation::bodyQIndex)
      .function("bodyNq", &WasmSimulation::bodyNq)
      .function("bodyMasses", &WasmSimulation::bodyMasses)
      .function("visuals", &WasmSimulation::visuals)
      .function("modelJson", &WasmSimulation::modelJson)
      .function("dofIndex", &WasmSimulation::dofIndex)
      .function("time", &WasmSimulation::time)
      .function("q", &WasmSimulation::q)
      .function("v", &WasmSimulation::v)
      .function("setState", &WasmSimulation::setState)
      .function("reset", &WasmSimulation::reset)
      .function("setAlgorithm", &WasmSimulation::setAlgorithm)
      .function("algorithm", &WasmSimulation::algorithm)
      .function("setIntegrator", &WasmSimulation::setIntegrator)
      .function("integrator", &WasmSimulation::integrator)
      .function("setTimeStep", &WasmSimulation::setTimeStep)
      .function("timeStep", &WasmSimulation::timeStep)
      .function("setThreads", &WasmSimulation::setThreads)
      .function("threads", &WasmSimulation::threads)
      .class_function("threadsAvailable", &WasmSimulation::threadsAvailable)
      .function("setGravity", &WasmSimulation::setGravity)
      .function("setGroundEnabled", &WasmSimulation::setGroundEnabled)
      .function("groundEnabled", &WasmSimulation::groundEnabled)
      .function("setGround", &WasmSimulation::setGround)
      .function("ground", &WasmSimulation::ground)
      .function("setContactSettings", &WasmSimulation::setContactSettings)
      .function("contactSettings", &WasmSimulation::contactSettings)
      .function("contactCount", &WasmSimulation::contactCount)
      .function("maxContacts", &WasmSimulation::maxContacts)
      .function("contactOverflow", &WasmSimulation::contactOverflow)
      .function("footBodies", &WasmSimulation::footBodies)
      .function("contacts", &WasmSimulation::contacts)
      .function("footLoads", &WasmSimulation::footLoads)
      .function("setLimitsEnabled", &WasmSimulation::setLimitsEnabled)
      .function("limitsEnabled", &WasmSimulation::limitsEnabled)
      .function("setTrackingTimeConstant", &WasmSimulation::setTrackingTimeConstant)
      .function("trackingTimeConstant", &WasmSimulation::trackingTimeConstant)
      .function("setAccelerationSolver", &WasmSimulation::setAccelerationSolver)
      .function("accelerationSolver", &WasmSimulation::accelerationSolver)
      .function("setControl", &WasmSimulation::setControl)
      .function("controlMode", &WasmSimulation::controlMode)
      .function("controlTarget", &WasmSimulation::controlTarget)
      .function("controlModes", &WasmSimulation::controlModes)
      .function("controlTargets", &WasmSimulation::controlTargets)
      .function("lock", &WasmSimulation::lock)
      .function("unlock", &WasmSimulation::unlock)
      .function("isLocked", &WasmSimulation::isLocked)
      .function("activeDofs", &WasmSimulation::activeDofs)
      .function("prescribedDofs", &WasmSimulation::prescribedDofs)
      .function("activeBodies", &WasmSimulation::activeBodies)
      .function("setExternalForce", &WasmSimulation::setExternalForce)
      .function("clearExternalForces", &WasmSimulation::clearExternalForces)
      .function("bodyPoint", &WasmSimulation::bodyPoint)
      .function("step", &WasmSimulation::step)
      .function("frame", &WasmSimulation::frame)
      .function("framePointer", &WasmSimulation::framePointer)
      .function("frameView", &WasmSimulation::frameView)
      .function("frameLayout", &WasmSimulation::frameLayout)
      .function("forwardDynamics", &WasmSimulation::forwardDynamics);
}
