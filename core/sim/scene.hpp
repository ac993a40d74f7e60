// Scene: a set of humans (core/human/human.hpp), the scene model built from them and the
// Simulator that runs it, edited while it runs. What the WebAssembly module (and any other
// front end) drives: the bindings convert values, the Scene decides.
//
// Every edit (setHumans, addHuman, removeHuman, setHuman, setHumanCount) rebuilds the model
// (buildScene) and a new Simulator, and carries over
//  * the settings: algorithm, integrator, dt, acceleration solver, limits on/off, tracking
//    time constant, gravity, ground and contact settings (a new Scene has the ground on;
//    the collision shapes are always humanContactShapes of the new model);
//  * each kept human's state (its slice of q and v; the root coordinates are a displacement
//    from that human's standing pose on the grid, core/human/human.hpp) and its controls
//    (mode and target of every DOF that is not Free; an angle trajectory of a preset
//    becomes its current value as a fixed target). The carried state becomes the reset
//    state, time starts at 0.
// New humans start standing in the scene layout with free DOFs. External forces are not
// carried. If the new model cannot be built (bad parameters: std::invalid_argument naming
// the human and the field) the Scene is left as it was.
//
// runScenario replaces everything by a core preset (core/sim/scenarios.hpp) with as many
// humans as now: default humans, the preset's dt, integrator, solver, gravity, ground and controls;
// only the algorithm is kept (limits and tracking time constant return to their defaults).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/human/human.hpp"
#include "core/multibody/data.hpp"
#include "core/sim/simulator.hpp"

namespace anthrodyn {

/// Some of a human's anthropometric inputs; the fields left empty come from a base human.
struct HumanParamsUpdate {
  std::optional<std::string> sex;
  std::optional<double> age;
  std::optional<double> height;
  std::optional<double> mass;
  std::optional<std::string> population;

  /// `base` with the given fields replaced (values unchecked: buildHuman checks them).
  HumanParams over(HumanParams base) const;
};

/// Where one human sits in the scene model: bodies [first_body, first_body + body_count),
/// DOFs (velocity indices) [first_dof, first_dof + dof_count), coordinates [first_q, first_q + nq).
struct HumanRange {
  int first_body = 0, body_count = 0;
  int first_dof = 0, dof_count = 0;
  int first_q = 0, nq = 0;
};

/// The range of every tree of m (a tree = a root with parent -1 and the bodies after it up
/// to the next root), in body order. Throws std::logic_error if a tree's bodies are not
/// contiguous (buildScene and buildHuman append each human contiguously).
std::vector<HumanRange> humanRanges(const Model& m);

class Scene {
 public:
  /// One default human (HumanParams()). max_humans in [1, kMaxSceneHumans] bounds every
  /// edit (the web page uses 100).
  explicit Scene(int max_humans = kMaxSceneHumans);
  /// These humans, standing in the scene layout.
  explicit Scene(const std::vector<HumanParams>& humans, int max_humans = kMaxSceneHumans);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  // ---- humans ------------------------------------------------------------------------
  int humanCount() const;
  int maxHumans() const;
  /// k in [0, humanCount()), else std::invalid_argument "human index = k: ...".
  const HumanParams& human(int k) const;
  const HumanRange& humanRange(int k) const;
  /// The human a body belongs to; body in [0, model().nbodies()), else std::invalid_argument.
  int humanOfBody(int body) const;

  /// Replace all humans (1..maxHumans()); every human starts standing, nothing is carried
  /// but the settings.
  void setHumans(const std::vector<HumanParams>& humans);
  /// Append a human whose missing fields are the last human's; the others keep their state
  /// and controls. Returns its index. Throws if there are already maxHumans().
  int addHuman(const HumanParamsUpdate& params = {});
  /// Remove human k (not the last one left); the others keep their state and controls.
  void removeHuman(int k);
  /// Rebuild human k with the given fields changed; every human, k included, keeps its
  /// state and controls.
  void setHuman(int k, const HumanParamsUpdate& params);
  /// n in [1, maxHumans()]: removes humans from the end or appends copies of the last one.
  void setHumanCount(int n);

  // ---- presets -----------------------------------------------------------------------
  /// A core preset for humanCount() humans (see the header comment).
  void runScenario(const std::string& name);
  /// The last preset run, or "custom" after any other edit (and at construction).
  const std::string& scenario() const;

  // ---- the simulation ----------------------------------------------------------------
  /// The current Simulator: settings, state, controls, stepping, outputs. Replaced by every
  /// edit above: do not keep the reference across one.
  Simulator& simulator();
  const Simulator& simulator() const;
  const Model& model() const;

  /// World position and velocity of a point given in body coordinates, at the current state.
  /// body as for humanOfBody; point_body must be finite.
  void bodyPoint(int body, const Vec3& point_body, Vec3& position_world, Vec3& velocity_world);

 private:
  /// Build the scene for hs: new human h takes state and controls from current human
  /// from[h] (-1, or past the end of `from`: standing, free). Commits only on success.
  void rebuild(const std::vector<HumanParams>& hs, const std::vector<int>& from);
  void adopt(std::unique_ptr<Simulator> sim, std::vector<HumanParams> hs, std::vector<HumanRange> ranges,
             const std::string& scenario);
  int checkedHuman(int k) const;

  int max_humans_;
  std::vector<HumanParams> humans_;
  std::vector<HumanRange> ranges_;
  std::unique_ptr<Simulator> sim_;
  std::unique_ptr<Data> data_;  ///< kinematics workspace of bodyPoint
  std::string scenario_ = "custom";
};

}  // namespace anthrodyn
