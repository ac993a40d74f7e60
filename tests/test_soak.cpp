// Short soak (issue 9): the schedule of tests/soak.hpp (8..12 weightless humans,
// semi-implicit Euler at 1 ms, limits on; every control mode, lock/unlock, external
// forces, add/remove humans by rebuilding the Simulator) for 2*10^4 steps. The 10^6-step
// run is the benchmark Soak/1e6 in native-bench/bench_soak.cpp.
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/soak.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define ANTHRODYN_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ANTHRODYN_ASAN 1
#endif
#endif

namespace {

using namespace anthrodyn;

#ifdef ANTHRODYN_ASAN
// Under AddressSanitizer a step is ~10x slower and freed memory sits in ASan's quarantine
// (RSS grows by design), so the run is shorter and the memory check is LeakSanitizer's.
constexpr long kSteps = 6000;
#else
constexpr long kSteps = 20000;
#endif

TEST(Soak, ShortRunExercisesEveryControlAndKeepsMemoryAndMomentumBounded) {
  soak::SoakResult r;
  ASSERT_NO_THROW(r = soak::runSoak(kSteps));
  std::printf("soak: %ld steps in %.1f s, %d rebuilds (+%d -%d, humans %d..%d), locks %ld unlocks %ld, "
              "RSS %.2f -> %.2f MB (max %.2f), drift L %.3g p %.3g (|L| <= %.3g, |p| <= %.3g), energy gain %.3g\n",
              r.steps, r.wall_s, r.rebuilds, r.adds, r.removes, r.min_humans, r.max_humans, r.locks, r.unlocks,
              r.rss_start_mb, r.rss_end_mb, r.rss_max_mb, r.max_angular_drift, r.max_linear_drift, r.max_abs_angular,
              r.max_abs_linear, r.max_energy_gain);
  EXPECT_EQ(r.steps, kSteps);
  EXPECT_EQ(r.phases, kSteps / 500);
  EXPECT_EQ(r.free_phases, kSteps / 2000);
  // The schedule really adds and removes humans, locks and unlocks, and uses every mode.
  EXPECT_GE(r.adds, 1);
  EXPECT_GE(r.removes, 1);
  EXPECT_EQ(r.rebuilds, r.adds + r.removes);
  EXPECT_GE(r.min_humans, 8);
  EXPECT_LE(r.max_humans, 12);
  EXPECT_GE(r.locks, 1);
  EXPECT_GE(r.unlocks, 1);
  EXPECT_LT(r.min_active_dofs, r.max_nv);  // locked DOFs left the integrated state
  for (int mode = 0; mode < 6; ++mode) EXPECT_GE(r.mode_sets[mode], 1) << controlModeName(static_cast<ControlMode>(mode));
  EXPECT_GE(r.trajectories, 1);
  EXPECT_GE(r.forces, 1);
  // Prescribed DOFs are kept inside their ranges by the schedule, force-controlled ones by
  // the limits (overshoot <= 2 dt |v|, docs/control.md): at the start of a free phase no
  // coordinate is more than 0.01 rad beyond its bound.
  EXPECT_LT(r.max_excursion, 0.01);
#ifndef ANTHRODYN_ASAN
  // Memory: after the 8 warm-up phases RSS may move by allocator slack (a rebuild to a
  // scene size not seen yet: a 12-human Simulator is < 2 MB), never by a scene per rebuild.
  ASSERT_GT(r.rss_start_mb, 0);
  EXPECT_LT(r.rss_max_mb - r.rss_start_mb, 2.0);
  EXPECT_LT(r.rss_end_mb - r.rss_start_mb, 2.0);
#endif
  // Free phases (0.5 s, no external force, no gravity, limits on): momentum is conserved
  // by the dynamics (limit stops are internal); what moves it is the O(dt) error of
  // semi-implicit Euler, largest at limit stops. The bounds of tests/soak.hpp: |dp| <= 0.5
  // kg m/s (0.7 mm/s of the CoM velocity of ~750 kg), |dL| <= 1 kg m^2/s per phase. Limit
  // stops are inelastic: the energy of a free phase may not grow by more than 1%.
  EXPECT_LT(r.max_linear_drift, 0.5);
  EXPECT_LT(r.max_angular_drift, 1.0);
  EXPECT_LT(r.max_energy_gain, 0.01);
}

}  // namespace
