// CTest "peer_agreement": every compiled-in peer engine must reproduce our ABA joint
// accelerations on the URDF problem to kAgreementTol (1e-6 relative) on several seeded
// random states, fixed and (where the peer supports it) floating base, and must differ
// (> 1e-2) from ours at a different state (the check is not vacuous). Prints one line
// per engine/base with the worst relative difference; exit code 1 if any exceeds it.
//   peer_agreement [ENGINE...]   (default: every engine compiled in)
//
// Instruction counts (not part of the test): run N timed calls of one engine inside
// callgrind instrumentation, so callgrind's total / N = instructions per call:
//   valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file=/dev/null
//     peer_agreement --count ENGINE fixed|floating N    (one line; ENGINE also Ours, OursNative)
#include <algorithm>
#include <cstdio>
#include <exception>
#include <cstdlib>
#include <cstring>
#include <string>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

#include "native-bench/peers/peer_common.hpp"

namespace {

using namespace anthrodyn;
using namespace anthrodyn::peers;

// Ours behind the Instance interface (for --count only).
class OursInstance : public Instance {
 public:
  explicit OursInstance(const Model& m) : m_(m), d_(m) {}
  void setState(const State& s) override { s_ = s; }
  void forward() override { aba(m_, d_, s_.q, s_.v, s_.tau); }
  VecX accelerations() override { return d_.qdd; }

 private:
  const Model& m_;
  Data d_;
  State s_;
};

int count(const std::string& engine, bool floating, long n) {
  std::unique_ptr<Instance> inst;
  const Model* model = &problem().model(floating);
  if (engine == "Ours") {
    inst = std::make_unique<OursInstance>(*model);
  } else if (engine == "OursNative") {
    model = &problem().native;
    inst = std::make_unique<OursInstance>(*model);
  } else {
    for (const Engine& e : engines())
      if (e.name == engine) inst = e.make(problem(), floating);
  }
  if (!inst) {
    std::fprintf(stderr, "unknown engine %s\n", engine.c_str());
    return 2;
  }
  inst->setState(randomState(*model, kBenchSeed));
  inst->call();  // warm-up outside the instrumentation
  CALLGRIND_START_INSTRUMENTATION;
  for (long k = 0; k < n; ++k) inst->call();
  CALLGRIND_STOP_INSTRUMENTATION;
  std::printf("%s %s: %ld calls instrumented\n", engine.c_str(), floating ? "floating" : "fixed", n);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 4 && std::strcmp(argv[1], "--count") == 0)
    return count(argv[2], std::strcmp(argv[3], "floating") == 0, argc >= 5 ? std::atol(argv[4]) : 100);
  constexpr unsigned kSeeds[] = {kBenchSeed, 1, 2, 3, 4, 5, 6, 7};
  bool ok = !engines().empty();
  if (!ok) std::printf("no peer engine compiled in\n");
  for (const Engine& e : engines()) {
    bool wanted = argc < 2;
    for (int k = 1; k < argc; ++k) wanted = wanted || e.name == argv[k];
    if (!wanted) continue;
    for (const bool floating : {false, true}) {
      const char* base = floating ? "floating" : "fixed";
      if (floating && !e.supports_floating) {
        std::printf("%-7s %-8s not supported (skipped)\n", e.name.c_str(), base);
        continue;
      }
      try {
        auto peer = e.make(problem(), floating);
        double worst = 0.0;
        for (const unsigned seed : kSeeds) worst = std::max(worst, agreement(*peer, floating, seed));
        // The check must be able to fail: the peer at one state against ours at another.
        const Model& m = problem().model(floating);
        peer->setState(randomState(m, kSeeds[1]));
        peer->forward();
        const double other = relDiff(peer->accelerations(), oursAccelerations(floating, randomState(m, kSeeds[2])));
        const bool pass = worst <= kAgreementTol && other > 1e-2;  // NaN fails
        ok = ok && pass;
        std::printf("%-7s %-8s max accel rel diff %.3e over %zu states (tol %.0e; %.2f against another state): %s\n",
                    e.name.c_str(), base, worst, std::size(kSeeds), kAgreementTol, other, pass ? "ok" : "FAIL");
      } catch (const std::exception& ex) {
        ok = false;
        std::printf("%-7s %-8s error: %s\n", e.name.c_str(), base, ex.what());
      }
    }
  }
  return ok ? 0 : 1;
}
