// Threads (docs/benchmarks.md "Threads"): a Simulator step of the stand preset (every joint
// angle-controlled: hybrid dynamics, on the ground: the cull and the compliant contacts), 1 ms,
// with the humans split over 1, 2 or 4 threads (Simulator::setThreads; the aba / hybrid
// recursions and the ground cull's kinematics run per thread, the rest of the step on the
// caller). Real time, not CPU time: the helpers' work is on other threads.
//
//   build/native-bench/anthrodyn_bench --benchmark_filter=Threads --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include "core/sim/scenarios.hpp"

namespace {

using namespace anthrodyn;

void BM_ThreadsStand(benchmark::State& state) {
  const int K = static_cast<int>(state.range(0)), T = static_cast<int>(state.range(1));
  auto sim = makeScenario("stand", K);
  if (state.range(2) == 1) sim->setIntegrator(IntegratorType::SemiImplicitEuler);
  sim->setThreads(T);
  sim->step(100);  // settled on the spheres
  for (auto _ : state) sim->step(1);
  state.counters["x_real_time"] = benchmark::Counter(1e-3 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ThreadsStand)
    ->Name("Threads/Stand")
    ->ArgNames({"humans", "threads", "euler"})
    ->ArgsProduct({{10, 100}, {1, 2, 4}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
