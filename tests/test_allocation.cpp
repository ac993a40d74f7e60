// No heap allocation inside a dynamics step (house rule; MuJoCo-style).
// The counters (operator new and malloc) are in tests/alloc_counter.hpp.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"

#include "tests/alloc_counter.hpp"

namespace {  // every test of this file (closed at its end)

namespace {
using namespace anthrodyn;
}  // namespace

// The counters themselves must work, or a zero below would prove nothing.
TEST(Allocation, CountersSeeAllocations) {
  const Counts c = countAllocations([] {
    int* volatile p = new int(3);  // (volatile: a new/delete pair may otherwise be elided)
    delete p;
    VecX x(1000);  // Eigen: std::malloc
    x.setZero();
  });
  EXPECT_GE(c.news, 1);
#if ANTHRODYN_COUNT_MALLOC
  EXPECT_GE(c.mallocs, 2);  // operator new forwards to malloc, plus the VecX
#endif
}

void expectNoAllocation(const Model& model, const char* what) {
  Data data(model);
  IntegratorWorkspace ws(model);
  std::mt19937 rng(7);
  VecX q = model.randomConfiguration(rng);
  VecX v = test::randomVector(rng, model.nv);
  const VecX a = test::randomVector(rng, model.nv);
  const VecX tau = test::randomVector(rng, model.nv, 10.0);
  ExternalForces fext(model.nbodies());
  for (auto& f : fext) f = test::randomVector(rng, 6);
  auto fdAba = [&](const VecX& qs, const VecX& vs, VecX& qdd) { qdd = aba(model, data, qs, vs, tau); };
  auto fdCrba = [&](const VecX& qs, const VecX& vs, VecX& qdd) {
    qdd = forwardDynamicsCrba(model, data, qs, vs, tau);
  };
  double sink = 0.0;

  struct Case {
    const char* name;
    std::function<void()> call;
  };
  // std::function objects are built here, outside the counting window.
  const std::vector<Case> cases = {
      {"forwardKinematics(q)", [&] { forwardKinematics(model, data, q); }},
      {"forwardKinematics(q, v)", [&] { forwardKinematics(model, data, q, v); }},
      {"forwardKinematics(q, v, a)", [&] { forwardKinematics(model, data, q, v, a); }},
      {"rnea", [&] { sink += rnea(model, data, q, v, a)[0]; }},
      {"rnea(fext)", [&] { sink += rnea(model, data, q, v, a, &fext)[0]; }},
      {"biasForces", [&] { sink += biasForces(model, data, q, v)[0]; }},
      {"crba", [&] { sink += crba(model, data, q)(0, 0); }},
      {"aba", [&] { sink += aba(model, data, q, v, tau)[0]; }},
      {"aba(fext)", [&] { sink += aba(model, data, q, v, tau, &fext)[0]; }},
      {"forwardDynamicsCrba", [&] { sink += forwardDynamicsCrba(model, data, q, v, tau)[0]; }},
      {"forwardDynamicsCrba(fext)", [&] { sink += forwardDynamicsCrba(model, data, q, v, tau, &fext)[0]; }},
      {"computeCenterOfMass", [&] { computeCenterOfMass(model, data, q, v); }},
      {"computeMomentum", [&] { computeMomentum(model, data, q, v); }},
      {"computeEnergy", [&] { sink += computeEnergy(model, data, q, v); }},
      {"stepRK4(aba)", [&] { stepRK4(model, ws, q, v, 1e-3, fdAba); }},
      {"stepSemiImplicitEuler(aba)", [&] { stepSemiImplicitEuler(model, ws, q, v, 1e-3, fdAba); }},
      {"stepRK4(crba)", [&] { stepRK4(model, ws, q, v, 1e-3, fdCrba); }},
      {"step(RK4, aba)", [&] { step(IntegratorType::RK4, model, ws, q, v, 1e-3, fdAba); }},
  };
  for (const Case& c : cases) {
    c.call();  // warm-up outside the window (nothing should be lazily sized, but be fair)
    const Counts n = countAllocations(c.call);
    EXPECT_EQ(n.news, 0) << what << ": " << c.name << " called operator new";
    EXPECT_EQ(n.mallocs, 0) << what << ": " << c.name << " called malloc";
  }
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(Allocation, NoneInDynamicsOnRandomTree) {
  std::mt19937 rng(3);
  expectNoAllocation(makeRandomTree(rng, 24), "random tree");
}

TEST(Allocation, NoneInDynamicsOnHumanoid) {
  expectNoAllocation(makeHumanoidTree(false), "humanoid");
  expectNoAllocation(makeHumanoidTree(true), "split humanoid");
}

}  // namespace
