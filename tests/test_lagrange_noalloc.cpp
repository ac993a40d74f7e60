// No heap allocation per call in the Lagrange dynamics and the maximal-coordinate integrator
// (house rule).
// The counters (operator new and malloc) are in tests/alloc_counter.hpp.
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <new>

#include "core/human/human.hpp"
#include "core/lagrange/lagrange.hpp"
#include "core/lagrange/maximal.hpp"
#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"
#include "tests/alloc_counter.hpp"

namespace {  // every test of this file (closed at its end)

namespace {
using namespace anthrodyn;
}  // namespace

TEST(LagrangeNoAlloc, CountersSeeAllocations) {
  const Counts c = countAllocations([] {
    int* volatile p = new int(3);  // (volatile: a new/delete pair may otherwise be elided)
    delete p;
    VecX x(1000);
    x.setZero();
  });
  EXPECT_GE(c.news, 1);
#if ANTHRODYN_COUNT_MALLOC
  EXPECT_GE(c.mallocs, 2);
#endif
}

void expectLagrangeNoAllocation(const Model& model, const char* what) {
  std::mt19937 rng(7);
  const VecX q = model.randomConfiguration(rng);
  const VecX v = test::randomVector(rng, model.nv);
  const VecX tau = test::randomVector(rng, model.nv, 10.0);
  ExternalForces fext(model.nbodies());
  for (auto& f : fext) f = test::randomVector(rng, 6);
  LagrangeDynamics tree(model);
  LagrangeDynamics loops(model);
  const int last = model.nbodies() - 1;
  loops.addLoopWeld(last, Vec3(0.1, 0, 0), last - 1, Vec3::Zero(), Mat3::Identity());
  loops.addWorldPin(last - 2, Vec3(0, 0.1, 0), Vec3(0.2, 0.3, 1.0));
  loops.addPointTrajectory(last - 3, Vec3::Zero(), [](double t) {
    PointTarget s;
    s.position = Vec3(std::sin(t), 0, 1);
    s.velocity = Vec3(std::cos(t), 0, 0);
    s.acceleration = Vec3(-std::sin(t), 0, 0);
    return s;
  });
  loops.addOrientationTrajectory(last - 4, [](double) { return OrientationTarget(); });
  LagrangeDynamics presc(model);
  for (int k = 0; k < model.nv; k += 4) presc.prescribeAcceleration(k, 0.5);
  MaximalSimulator sim(model);
  sim.dynamics().addWorldPin(0, Vec3::Zero(), Vec3(0, 0, 1));
  sim.setReducedState(q, v);
  const VecX zero = VecX::Zero(model.nv);
  double sink = 0.0;
  struct Case {
    const char* name;
    std::function<void()> call;
  };
  const std::vector<Case> cases = {
      {"forwardDynamics", [&] { sink += tree.forwardDynamics(model, q, v, tau)[0]; }},
      {"forwardDynamics(fext)", [&] { sink += tree.forwardDynamics(model, q, v, tau, &fext)[0]; }},
      {"jointForces", [&] { sink += tree.jointForces()[0][0]; }},
      {"forwardDynamics(loops, t)", [&] { sink += loops.forwardDynamics(model, q, v, tau, 0.3, &fext)[0]; }},
      {"forwardDynamics(prescribed)", [&] { sink += presc.forwardDynamics(model, q, v, tau)[0]; }},
      {"MaximalSimulator::step", [&] { sim.step(1e-3, zero); }},
      {"MaximalSimulator::drift", [&] { sink += sim.drift().joint_position; }},
  };
  for (const Case& c : cases) {
    c.call();  // warm-up outside the window
    const Counts n = countAllocations(c.call);
    EXPECT_EQ(n.news, 0) << what << ": " << c.name << " called operator new";
    EXPECT_EQ(n.mallocs, 0) << what << ": " << c.name << " called malloc";
  }
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(LagrangeNoAlloc, RandomTree) {
  std::mt19937 rng(3);
  expectLagrangeNoAllocation(makeRandomTree(rng, 24), "random tree");
}

TEST(LagrangeNoAlloc, Human) { expectLagrangeNoAllocation(buildHuman(HumanParams{}), "human"); }

}  // namespace
