// Soak run (issue 9): the schedule of tests/soak.hpp for 10^6 steps (semi-implicit Euler,
// 1 ms: 1000 s of simulated time on 8..12 humans; about a minute of wall time).
//
//   cmake --build build-soak -j2 --target anthrodyn_bench
//   build-soak/native-bench/anthrodyn_bench --benchmark_filter=Soak
//   ANTHRODYN_SOAK_STEPS=20000 build-soak/native-bench/anthrodyn_bench --benchmark_filter=Soak   # short
//
// Result (2026-12-12, shared 2-core machine, nice 10, load 4..13): 10^6 steps, 68.5 s CPU
// (550 s wall), humans 8..12, 596 rebuilds (298 adds, 298 removes), 91667 locks, 90156
// unlocks, RSS 7.29 MB after warm-up -> 7.80 MB at the end (max 8.38, +0.52 MB), worst
// free-phase drift |dp| 1.09 kg m/s, |dL| 1.56 kg m^2/s, energy gain -8% (always lost).
// Counters: RSS after warm-up, at the end and the maximum after warm-up [MB]; worst
// momentum drift and energy gain over the free weightless phases (definitions in
// tests/soak.hpp); humans, rebuilds, locks. An exception (e.g. the simulator's
// non-finite-state guard) fails the benchmark with SkipWithError.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <exception>

#include "tests/soak.hpp"

namespace {

void Soak(benchmark::State& state) {
  const char* env = std::getenv("ANTHRODYN_SOAK_STEPS");
  const long steps = env ? std::atol(env) : 1000000;
  for (auto _ : state) {
    anthrodyn::soak::SoakResult r;
    try {
      r = anthrodyn::soak::runSoak(steps);
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      return;
    }
    state.counters["steps"] = static_cast<double>(r.steps);
    state.counters["wall_s"] = r.wall_s;
    state.counters["rebuilds"] = r.rebuilds;
    state.counters["adds"] = r.adds;
    state.counters["removes"] = r.removes;
    state.counters["humans_min"] = r.min_humans;
    state.counters["humans_max"] = r.max_humans;
    state.counters["locks"] = static_cast<double>(r.locks);
    state.counters["unlocks"] = static_cast<double>(r.unlocks);
    state.counters["min_active_dofs"] = r.min_active_dofs;
    state.counters["rss_start_MB"] = r.rss_start_mb;
    state.counters["rss_end_MB"] = r.rss_end_mb;
    state.counters["rss_max_MB"] = r.rss_max_mb;
    state.counters["rss_growth_MB"] = r.rss_end_mb - r.rss_start_mb;
    state.counters["drift_L"] = r.max_angular_drift;
    state.counters["drift_p"] = r.max_linear_drift;
    state.counters["max_L"] = r.max_abs_angular;
    state.counters["max_p"] = r.max_abs_linear;
    state.counters["energy_gain"] = r.max_energy_gain;
  }
}
BENCHMARK(Soak)->Name("Soak/1e6")->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
