#include "core/sim/scene.hpp"

#include <stdexcept>
#include <utility>

#include "core/algorithms/kinematics.hpp"
#include "core/sim/scenarios.hpp"

namespace anthrodyn {

namespace {

void checkIndex(int i, int n, const char* what) {
  if (i < 0 || i >= n)
    throw std::invalid_argument(std::string(what) + " = " + std::to_string(i) + ": must be an integer index in [0, " +
                                std::to_string(n) + ")");
}

/// Settings of `from` onto `to` (the list in scene.hpp).
void carrySettings(const Simulator& from, Simulator& to) {
  to.setAlgorithm(from.algorithm());
  to.setIntegrator(from.integrator());
  to.setTimeStep(from.timeStep());
  to.setAccelerationSolver(from.accelerationSolver());
  to.setLimitsEnabled(from.limitsEnabled());
  to.setTrackingTimeConstant(from.trackingTimeConstant());
  to.setGravity(from.model().gravity);
  to.setGround(from.ground());
  to.setContactSettings(from.contactSettings());
  to.setThreads(from.threads());
}

/// The human of `from` that new human h comes from, or nullptr (a new human, or a
/// different DOF layout: it starts standing).
const HumanRange* source(const std::vector<int>& from, size_t h, const std::vector<HumanRange>& old_ranges,
                         const HumanRange& dst) {
  if (h >= from.size() || from[h] < 0 || from[h] >= static_cast<int>(old_ranges.size())) return nullptr;
  const HumanRange& src = old_ranges[from[h]];
  return src.nq == dst.nq && src.dof_count == dst.dof_count ? &src : nullptr;
}

/// Each new human's q and v slice from its source human; the result is `to`'s (reset) state.
void carryState(const Simulator& from, const std::vector<HumanRange>& old_ranges, Simulator& to,
                const std::vector<HumanRange>& new_ranges, const std::vector<int>& map) {
  VecX q = to.q(), v = to.v();
  for (size_t h = 0; h < new_ranges.size(); ++h) {
    const HumanRange& dst = new_ranges[h];
    const HumanRange* src = source(map, h, old_ranges, dst);
    if (!src) continue;
    q.segment(dst.first_q, dst.nq) = from.q().segment(src->first_q, src->nq);
    v.segment(dst.first_dof, dst.dof_count) = from.v().segment(src->first_dof, src->dof_count);
  }
  to.setState(q, v);
}

/// Each new human's non-free controls from its source human (after carryState: a Locked
/// DOF welds at the carried value).
void carryControls(const Simulator& from, const std::vector<HumanRange>& old_ranges, Simulator& to,
                   const std::vector<HumanRange>& new_ranges, const std::vector<int>& map) {
  for (size_t h = 0; h < new_ranges.size(); ++h) {
    const HumanRange& dst = new_ranges[h];
    const HumanRange* src = source(map, h, old_ranges, dst);
    if (!src) continue;
    for (int k = 0; k < dst.dof_count; ++k) {
      const ControlMode mode = from.controlMode(src->first_dof + k);
      if (mode != ControlMode::Free) to.setControl(dst.first_dof + k, mode, from.controlTarget(src->first_dof + k));
    }
  }
}

}  // namespace

HumanParams HumanParamsUpdate::over(HumanParams base) const {
  if (sex) base.sex = *sex;
  if (age) base.age = *age;
  if (height) base.height = *height;
  if (mass) base.mass = *mass;
  if (population) base.population = *population;
  return base;
}

std::vector<HumanRange> humanRanges(const Model& m) {
  std::vector<HumanRange> rs;
  for (int b = 0; b < m.nbodies(); ++b) {
    if (m.parent[b] == -1) {
      HumanRange r;
      r.first_body = b;
      r.first_q = m.idx_q[b];
      r.first_dof = m.idx_v[b];
      rs.push_back(r);
    }
    if (rs.empty() || m.root[b] != rs.back().first_body)
      throw std::logic_error("scene model: human trees are not contiguous in body order");
    HumanRange& r = rs.back();
    r.body_count = b - r.first_body + 1;
    r.nq = m.idx_q[b] + m.joints[b].nq - r.first_q;
    r.dof_count = m.idx_v[b] + m.joints[b].nv - r.first_dof;
  }
  return rs;
}

Scene::Scene(int max_humans) : Scene(std::vector<HumanParams>{HumanParams()}, max_humans) {}

Scene::Scene(const std::vector<HumanParams>& humans, int max_humans) : max_humans_(max_humans) {
  if (max_humans < 1 || max_humans > kMaxSceneHumans)
    throw std::invalid_argument("maximum number of humans = " + std::to_string(max_humans) + ": must be in [1, " +
                                std::to_string(kMaxSceneHumans) + "]");
  setHumans(humans);
}

Scene::~Scene() = default;

int Scene::humanCount() const { return static_cast<int>(humans_.size()); }
int Scene::maxHumans() const { return max_humans_; }

int Scene::checkedHuman(int k) const {
  checkIndex(k, humanCount(), "human index");
  return k;
}

const HumanParams& Scene::human(int k) const { return humans_[checkedHuman(k)]; }
const HumanRange& Scene::humanRange(int k) const { return ranges_[checkedHuman(k)]; }

int Scene::humanOfBody(int body) const {
  checkIndex(body, model().nbodies(), "body index");
  for (int h = 0; h < humanCount(); ++h)
    if (body >= ranges_[h].first_body && body < ranges_[h].first_body + ranges_[h].body_count) return h;
  throw std::logic_error("Scene: body " + std::to_string(body) + " belongs to no human");
}

void Scene::setHumans(const std::vector<HumanParams>& humans) {
  const int n = static_cast<int>(humans.size());
  if (n < 1 || n > max_humans_)
    throw std::invalid_argument("number of humans = " + std::to_string(n) + ": must be in [1, " +
                                std::to_string(max_humans_) + "]");
  rebuild(humans, {});
}

int Scene::addHuman(const HumanParamsUpdate& params) {
  if (humanCount() >= max_humans_)
    throw std::invalid_argument("addHuman: already " + std::to_string(max_humans_) + " humans (the maximum)");
  std::vector<HumanParams> hs = humans_;
  hs.push_back(params.over(humans_.back()));
  std::vector<int> from;
  for (int h = 0; h < humanCount(); ++h) from.push_back(h);
  rebuild(hs, from);  // the new human: past the end of `from`
  return humanCount() - 1;
}

void Scene::removeHuman(int k) {
  checkedHuman(k);
  if (humanCount() == 1) throw std::invalid_argument("removeHuman: cannot remove the last human");
  std::vector<HumanParams> hs;
  std::vector<int> from;
  for (int h = 0; h < humanCount(); ++h)
    if (h != k) {
      hs.push_back(humans_[h]);
      from.push_back(h);
    }
  rebuild(hs, from);
}

void Scene::setHuman(int k, const HumanParamsUpdate& params) {
  checkedHuman(k);
  std::vector<HumanParams> hs = humans_;
  hs[k] = params.over(humans_[k]);
  std::vector<int> from;
  for (int h = 0; h < humanCount(); ++h) from.push_back(h);
  rebuild(hs, from);
}

void Scene::setHumanCount(int n) {
  if (n < 1 || n > max_humans_)
    throw std::invalid_argument("number of humans = " + std::to_string(n) + ": must be an integer in [1, " +
                                std::to_string(max_humans_) + "]");
  std::vector<HumanParams> hs;
  std::vector<int> from;
  for (int h = 0; h < n; ++h) {
    hs.push_back(h < humanCount() ? humans_[h] : humans_.back());
    from.push_back(h < humanCount() ? h : -1);
  }
  rebuild(hs, from);
}

void Scene::runScenario(const std::string& name) {
  std::unique_ptr<Simulator> sim = makeScenario(name, humanCount(), sim_->algorithm());
  sim->setThreads(sim_->threads());  // a preset sets the physics, not the machine
  std::vector<HumanRange> rs = humanRanges(sim->model());
  std::vector<HumanParams> hs(rs.size(), HumanParams());  // the presets build default humans
  adopt(std::move(sim), std::move(hs), std::move(rs), name);
}

const std::string& Scene::scenario() const { return scenario_; }

Simulator& Scene::simulator() { return *sim_; }
const Simulator& Scene::simulator() const { return *sim_; }
const Model& Scene::model() const { return sim_->model(); }

void Scene::bodyPoint(int body, const Vec3& point_body, Vec3& position_world, Vec3& velocity_world) {
  checkIndex(body, model().nbodies(), "body index");
  if (!point_body.allFinite()) throw std::invalid_argument("point (body frame): must be finite");
  forwardKinematics(model(), *data_, sim_->q(), sim_->v());
  position_world = bodyPointWorld(*data_, body, point_body);
  velocity_world = bodyPointVelocityWorld(*data_, body, point_body);
}

void Scene::rebuild(const std::vector<HumanParams>& hs, const std::vector<int>& from) {
  Model m = buildScene(hs);
  std::vector<HumanRange> rs = humanRanges(m);
  if (rs.size() != hs.size())
    throw std::logic_error("scene model: " + std::to_string(rs.size()) + " trees for " + std::to_string(hs.size()) +
                           " humans");
  auto sim = std::make_unique<Simulator>(std::move(m));
  sim->setContactShapes(humanContactShapes(sim->model(), hs));
  if (!sim_) {  // a new scene stands on the ground
    Ground g;
    g.enabled = true;
    sim->setGround(g);
  }
  if (sim_) {
    carrySettings(*sim_, *sim);
    carryState(*sim_, ranges_, *sim, rs, from);
    carryControls(*sim_, ranges_, *sim, rs, from);
  }
  adopt(std::move(sim), hs, std::move(rs), "custom");
}

void Scene::adopt(std::unique_ptr<Simulator> sim, std::vector<HumanParams> hs, std::vector<HumanRange> ranges,
                  const std::string& scenario) {
  auto data = std::make_unique<Data>(sim->model());
  sim_ = std::move(sim);
  data_ = std::move(data);
  humans_ = std::move(hs);
  ranges_ = std::move(ranges);
  scenario_ = scenario;
}

}  // namespace anthrodyn
