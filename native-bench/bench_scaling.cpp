// Scaling benchmarks (issue 7): one call of each method on scenes of K humans,
// K in {1, 2, 5, 10, 20, 50, 100, 1000} (16 segments, 39 DOF each).
//
//   Fig1/ABA/<K>, Fig1/Lagrange/<K>     the seed's Fig. 1 (native-bench/fig1.mjs plots them)
//   Scale/<method>/<K>                 RNEA, CRBA (K <= 100), Hybrid_m{0,11,33},
//                                      TestForce_m{0,11,33}, Step_Euler, Step_RK4
//
// The cases themselves (state, prescribed DOFs, simulator settings) are in
// native-bench/portable/cases.hpp, shared with the portable (native + WebAssembly)
// harness. Hybrid m is per human (K*m prescribed); test-force m is in total (on human 0):
// see cases.hpp for why. CRBA stops at K = 100: its dense M is O(N^2) memory by
// definition (12 GB at K = 1000).
//
//   scripts/bench.sh [--quick]        builds, runs these, writes the CSV/SVG/summary
//   build-bench/native-bench/anthrodyn_bench --benchmark_filter='^(Fig1|Scale)/'
//
// Counters: humans, dof, ns_per_human (CPU time of one call / K, in ns).
#include <benchmark/benchmark.h>

#include <string>

#include "native-bench/portable/cases.hpp"

namespace {

using anthrodyn::bench::makeCase;

const int kHumans[] = {1, 2, 5, 10, 20, 50, 100, 1000};

void runCase(benchmark::State& st, const std::string& name, int K) {
  auto c = makeCase(name, K);
  for (auto _ : st) {
    c->run();
    benchmark::DoNotOptimize(c->out());
    benchmark::ClobberMemory();
  }
  st.counters["humans"] = K;
  st.counters["dof"] = c->dof;
  // Iteration-invariant rate, inverted: seconds / (iterations * K * 1e-9) = ns per human.
  st.counters["ns_per_human"] = benchmark::Counter(
      K * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void registerAll(const std::string& prefix, const std::string& name, int max_humans) {
  for (int K : kHumans) {
    if (K > max_humans) continue;
    benchmark::RegisterBenchmark((prefix + "/" + name + "/" + std::to_string(K)).c_str(),
                                 [name, K](benchmark::State& st) { runCase(st, name, K); })
        ->Unit(benchmark::kMicrosecond);
  }
}

const bool registered = [] {
  registerAll("Fig1", "ABA", 1000);
  registerAll("Fig1", "Lagrange", 1000);
  registerAll("Scale", "RNEA", 1000);
  registerAll("Scale", "CRBA", anthrodyn::bench::kCrbaMaxHumans);
  for (const char* m : {"0", "11", "33"}) registerAll("Scale", std::string("Hybrid_m") + m, 1000);
  for (const char* m : {"0", "11", "33"}) registerAll("Scale", std::string("TestForce_m") + m, 1000);
  registerAll("Scale", "Step_Euler", 1000);
  registerAll("Scale", "Step_RK4", 1000);
  return true;
}();

}  // namespace
