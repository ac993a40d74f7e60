// Peers side by side (issue 7): one model, one state, several engines.
//
// The problem: our default human (buildHuman(HumanParams{})) exported once with writeUrdf.
// Its multi-DOF joints become chains of revolute joints through massless links; MuJoCo
// rejects moving bodies without mass, so the massless links get kTinyMass / kTinyInertia
// in the URDF TEXT, and every engine -- ours included (readUrdf of the same text) -- loads
// that one text: identical physics, to the rounding of the numbers in the file.
//   fixed    : the pelvis (URDF root link) welded to the world at the origin, 33 DOF
//   floating : the pelvis a free body, 6 + 33 DOF
// States are in OUR URDF model's coordinates (revolute angles; free root q = [p; quat
// (x, y, z, w)], v = [w; v] of the pelvis in the pelvis frame, docs/conventions.md); each
// peer maps them to its own by joint NAME and converts its accelerations back to ours.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/anthrodyn.hpp"

namespace anthrodyn::peers {

/// Mass [kg] and principal moment [kg m^2] of the URDF chain links (physically massless).
constexpr double kTinyMass = 1e-9;
constexpr double kTinyInertia = 1e-12;
/// Agreement required before timing: ||a_peer - a_ours|| / ||a_ours||.
constexpr double kAgreementTol = 1e-6;
/// Seed of the state the benchmarks time (the agreement test uses this one and more).
constexpr unsigned kBenchSeed = 42;

struct Problem {
  std::string urdf_text;  ///< writeUrdf(human, tiny masses)
  std::string urdf_path;  ///< the same text in a temporary file (for loaders that want a path)
  Model native;           ///< buildHuman(HumanParams{}): 16 bodies, 39 DOF, free pelvis
  Model fixed;            ///< readUrdf(urdf_text, false)
  Model floating;         ///< readUrdf(urdf_text, true)
  const Model& model(bool floating_base) const { return floating_base ? floating : fixed; }
};

/// Built once, on first use.
const Problem& problem();

struct State {
  VecX q, v, tau;
};
/// Seeded state of `m` (no spherical joints): joint angles U(-0.5, 0.5) rad, rates U(-1, 1) rad/s, torques
/// U(-10, 10) N m; a free root gets a position U(-0.5, 0.5) m, a uniformly random unit
/// quaternion, body twist U(-1, 1) and zero generalized force (it is unactuated).
State randomState(const Model& m, unsigned seed);

/// ||a - b|| / ||b||.
double relDiff(const VecX& a, const VecX& b);

/// One peer engine loaded with the problem (one base mode).
class Instance {
 public:
  virtual ~Instance() = default;
  /// Set (q, v, tau) given in our URDF model's coordinates.
  virtual void setState(const State& s) = 0;
  /// Forward dynamics at the state last set.
  virtual void forward() = 0;
  /// The timed call: forward() plus whatever the engine must redo so that it does not
  /// reuse results cached from the previous call (DART: lazy kinematics; Bullet: joint
  /// rotations computed in setJointPos). Ours computes everything from q in aba().
  virtual void call() { forward(); }
  /// Accelerations of the last forward(), converted to our URDF model's v convention.
  virtual VecX accelerations() = 0;
};

struct Engine {
  std::string name;       ///< "MuJoCo", "DART", "Bullet"
  bool supports_floating; ///< false: only the fixed-base problem
  std::function<std::unique_ptr<Instance>(const Problem&, bool floating)> make;
};

/// Engines compiled in (each peer_<name>.cpp registers itself at static init).
std::vector<Engine>& engines();
struct RegisterEngine {
  explicit RegisterEngine(Engine e) { engines().push_back(std::move(e)); }
};

/// ABA of our URDF model at s.
VecX oursAccelerations(bool floating, const State& s);
/// rel diff of an instance against ours at the state of `seed` (sets that state).
double agreement(Instance& peer, bool floating, unsigned seed);

}  // namespace anthrodyn::peers
