// The scaling benchmark cases (issue 7), shared by the Google Benchmark file
// native-bench/bench_scaling.cpp and the portable harness native-bench/portable/bench.cpp
// (which is compiled both natively and to WebAssembly), so that every timing of a case
// runs the same code. One Case = one scene of K humans (core/human/human.hpp buildScene) with a
// fixed random state; run() is one call of the method, the unit that is timed.
//
// Case names:
//   ABA, RNEA, CRBA, Lagrange      one call of aba / rnea / crba (M only) /
//                                  LagrangeDynamics::forwardDynamics (assemble, factor, solve)
//   Hybrid_m<m>                    hybridDynamics with m prescribed joint DOFs PER HUMAN
//                                  (the first m joint DOFs after the 6 root DOFs; m <= 33,
//                                  33 = every joint DOF): K*m prescribed in total
//   TestForce_m<m>                 test-force method over ABA with m prescribed DOFs IN TOTAL,
//                                  all on human 0 (same DOFs as Hybrid_m<m> on that human):
//                                  (m + 1) ABA calls + 1 refinement call + an m x m Cholesky.
//                                  m per human would be K*m test forces, O(K^2 m N) per call
//                                  (33000 ABA calls of a 39000-DOF scene at K = 1000), so m
//                                  is total and fixed; the cost is then linear in K.
//   Step_Euler, Step_RK4           one Simulator::step (dt = 1 ms, ABA, no gravity, limits
//                                  off, every root moving up at 0.5 m/s: no contact or limit
//                                  events, so every step costs the same; the reduced model
//                                  is built before the first timed step)
#pragma once

#include <cstdlib>
#include <utility>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/algorithms/aba.hpp"
#include "core/algorithms/crba.hpp"
#include "core/algorithms/hybrid.hpp"
#include "core/algorithms/rnea.hpp"
#include "core/control/test_force.hpp"
#include "core/human/human.hpp"
#include "core/lagrange/lagrange.hpp"
#include "core/sim/simulator.hpp"

namespace anthrodyn::bench {

/// CRBA fills a dense nv x nv M: 39000^2 doubles = 12 GB at K = 1000, O(N^2) by
/// definition; it is run up to this many humans only.
constexpr int kCrbaMaxHumans = 100;

inline Model scene(int K) { return buildScene(std::vector<HumanParams>(static_cast<size_t>(K))); }

class Case {
 public:
  virtual ~Case() = default;
  virtual void run() = 0;
  /// Output of the last run (for DoNotOptimize and a checksum).
  virtual const double* out() const = 0;
  int humans = 0;
  int dof = 0;
};

namespace detail {

/// Model + random state (seed fixed: every build times the same numbers).
struct SceneState {
  Model model;
  Data data;
  VecX q, v, tau, a;
  explicit SceneState(int K) : SceneState(scene(K)) {}
  explicit SceneState(Model m) : model(std::move(m)), data(model) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    q = model.randomConfiguration(rng);
    v.resize(model.nv);
    tau.resize(model.nv);
    a.resize(model.nv);
    for (int k = 0; k < model.nv; ++k) {
      v[k] = U(rng);
      tau[k] = 10.0 * U(rng);
      a[k] = U(rng);
    }
  }
};

/// The first m joint DOFs (after the 6 root DOFs) of each of the first `humans` humans.
inline std::vector<char> prescribedMask(int nv, int humans, int m) {
  std::vector<char> p(static_cast<size_t>(nv), 0);
  for (int h = 0; h < humans; ++h)
    for (int k = 0; k < m; ++k) p[static_cast<size_t>(kHumanDofs * h + 6 + k)] = 1;
  return p;
}

struct AbaCase : Case, SceneState {
  const VecX* r = nullptr;
  explicit AbaCase(int K) : SceneState(K) {}
  void run() override { r = &aba(model, data, q, v, tau); }
  const double* out() const override { return r->data(); }
};

struct RneaCase : Case, SceneState {
  const VecX* r = nullptr;
  explicit RneaCase(int K) : SceneState(K) {}
  void run() override { r = &rnea(model, data, q, v, a); }
  const double* out() const override { return r->data(); }
};

struct CrbaCase : Case, SceneState {
  const MatX* r = nullptr;
  explicit CrbaCase(int K) : SceneState(K) {}
  void run() override { r = &crba(model, data, q); }
  const double* out() const override { return r->data(); }
};

struct LagrangeCase : Case, SceneState {
  LagrangeDynamics lag;
  const VecX* r = nullptr;
  explicit LagrangeCase(int K) : SceneState(K), lag(model) {}
  void run() override { r = &lag.forwardDynamics(model, q, v, tau); }
  const double* out() const override { return r->data(); }
};

struct HybridCase : Case, SceneState {
  HybridWorkspace ws;
  std::vector<char> presc;
  HybridCase(int K, int m) : SceneState(K), ws(model), presc(prescribedMask(model.nv, K, m)) {}
  void run() override { hybridDynamics(model, data, ws, q, v, tau, a, presc); }
  const double* out() const override { return ws.qdd.data(); }
};

struct TestForceCase : Case, SceneState {
  TestForceSolver tf;
  std::vector<char> presc;
  TestForceCase(int K, int m)
      : SceneState(K), tf(model.nv, m), presc(prescribedMask(model.nv, 1, m)) {}
  void run() override {
    tf.solve([this](const VecX& t, VecX& acc) { acc = aba(model, data, q, v, t); }, tau, a, presc);
  }
  const double* out() const override { return tf.qdd().data(); }
};

struct StepCase : Case {
  Simulator sim;
  StepCase(int K, IntegratorType integ) : sim(scene(K)) {
    sim.setIntegrator(integ);
    sim.setTimeStep(1e-3);
    sim.setAlgorithm(Algorithm::ABA);
    sim.setGravity(Vec3::Zero());
    sim.setLimitsEnabled(false);
    VecX v0 = VecX::Zero(sim.model().nv);
    // Free-root velocity is the body-frame twist [w; v] (docs/conventions.md): entry 5 is
    // v_z, straight up for the upright neutral pelvis. (Entry 2, w_z, used before, spun
    // every human about its vertical axis instead; with limits off a spinning human
    // drifts into an Euler-joint gimbal lock after ~1e5 Euler steps and the NaN guard stops it.)
    for (int h = 0; h < K; ++h) v0[kHumanDofs * h + 5] = 0.5;
    sim.setState(sim.q(), v0);
    // setState (like reset and every lock change) leaves the reduced model to be rebuilt by
    // the next step: build it here, or the first timed call pays it (at K = 1000 a rebuild
    // costs about 30 steps, and a repetition of ~200 steps at that K timed it as +60 %).
    sim.step(0);
  }
  // No periodic reset (it rebuilt the reduced model too): the motion is a uniform
  // translation (no gravity, forces or joint motion), so the joint state stays where it is
  // and only the root heights grow, 0.5 mm a step, which no step's cost depends on.
  void run() override { sim.step(1); }
  const double* out() const override { return sim.q().data(); }
};

inline int suffixInt(const std::string& name, const std::string& prefix) {
  const std::string s = name.substr(prefix.size());
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
    throw std::invalid_argument("bench case '" + name + "': expected " + prefix + "<integer>");
  return std::atoi(s.c_str());
}

}  // namespace detail

/// Throws std::invalid_argument for an unknown name, m outside [0, 33], or CRBA above
/// kCrbaMaxHumans humans.
inline std::unique_ptr<Case> makeCase(const std::string& name, int K) {
  using namespace detail;
  if (K < 1) throw std::invalid_argument("bench case " + name + ": K must be >= 1");
  std::unique_ptr<Case> c;
  auto m_of = [&](const std::string& prefix) {
    const int m = suffixInt(name, prefix);
    if (m > kHumanDofs - 6) throw std::invalid_argument("bench case " + name + ": m must be <= 33");
    return m;
  };
  if (name == "ABA") c = std::make_unique<AbaCase>(K);
  else if (name == "RNEA") c = std::make_unique<RneaCase>(K);
  else if (name == "CRBA") {
    if (K > kCrbaMaxHumans) throw std::invalid_argument("bench case CRBA: dense M, K <= 100 only");
    c = std::make_unique<CrbaCase>(K);
  } else if (name == "Lagrange") c = std::make_unique<LagrangeCase>(K);
  else if (name.rfind("Hybrid_m", 0) == 0) c = std::make_unique<HybridCase>(K, m_of("Hybrid_m"));
  else if (name.rfind("TestForce_m", 0) == 0) c = std::make_unique<TestForceCase>(K, m_of("TestForce_m"));
  else if (name == "Step_Euler") c = std::make_unique<StepCase>(K, IntegratorType::SemiImplicitEuler);
  else if (name == "Step_RK4") c = std::make_unique<StepCase>(K, IntegratorType::RK4);
  else throw std::invalid_argument("unknown bench case '" + name + "'");
  c->humans = K;
  c->dof = kHumanDofs * K;
  return c;
}

}  // namespace anthrodyn::bench
