// CTest "peer_agreement": every compiled-in peer engine must reproduce our ABA joint
// accelerations on the URDF problem to kAgreementTol (1e-6 relative) on several seeded
// random states, fixed and (where the peer supports it) floating base. Prints one line
// per engine/base with the worst relative difference; exit code 1 if any exceeds it.
//   peer_agreement [ENGINE...]   (default: every engine compiled in)
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>

#include "native-bench/peers/peer_common.hpp"

int main(int argc, char** argv) {
  using namespace anthrodyn::peers;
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
        const bool pass = worst <= kAgreementTol;  // NaN fails
        ok = ok && pass;
        std::printf("%-7s %-8s max accel rel diff %.3e over %zu states (tol %.0e): %s\n", e.name.c_str(), base, worst,
                    std::size(kSeeds), kAgreementTol, pass ? "ok" : "FAIL");
      } catch (const std::exception& ex) {
        ok = false;
        std::printf("%-7s %-8s error: %s\n", e.name.c_str(), base, ex.what());
      }
    }
  }
  return ok ? 0 : 1;
}
