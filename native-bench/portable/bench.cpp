// Portable timing harness (issue 7, "WASM against native"): the scaling cases of
// native-bench/portable/cases.hpp timed with std::chrono only (no Google Benchmark), so
// the same source compiles natively (g++) and to WebAssembly (emscripten) and runs under
// Node. scripts/bench.sh builds and runs both and prints wasm/native per case.
//
//   anthrodyn_portable_bench [--quick] [--cases ABA,RNEA,...] [--humans 1,10,100] [--label NAME]
//
// Output: one JSON object per line,
//   {"label":"native","case":"ABA","K":10,"dof":390,"ns":12345.6,"min_ns":...,"wall_ns":...,
//    "batches":15,"calls":64,"out0":...}
// ns = median over `batches` batches of the CPU time of one call (each batch = `calls`
// consecutive calls, `calls` chosen so a batch takes >= 20 ms, 2 ms with --quick, after a
// warm-up of 0.2 s, with --quick too: under Node a shorter one times V8's baseline code for
// the first K of a case, up to 5x the optimised time); min_ns =
// the fastest batch; wall_ns = median wall time. CPU time because the machine is shared:
// natively CLOCK_PROCESS_CPUTIME_ID, under Node process.cpuUsage() (user + system of the
// whole Node process, so it includes V8's background compile threads; the median leaves
// the first tier-up batches out). out0 =
// first entry of the output after the first call (the same on every build up to rounding:
// the two builds compute the same thing). Exit status 1 if any case throws.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include "native-bench/portable/cases.hpp"

#ifdef __EMSCRIPTEN__
#include <emscripten.h>
// clang-format off
EM_JS(double, cpuSeconds, (), { const u = process.cpuUsage(); return (u.user + u.system) * 1e-6; });
// clang-format on
#else
#include <ctime>
static double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
#endif

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

double seconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double>(d).count(); }

struct Batch {
  double cpu, wall;  // seconds
};

Batch timeBatch(anthrodyn::bench::Case& c, long calls) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpuSeconds();
  for (long i = 0; i < calls; ++i) c.run();
  const double c1 = cpuSeconds();
  return {c1 - c0, seconds(std::chrono::steady_clock::now() - t0)};
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  std::string label =
#ifdef __EMSCRIPTEN__
      "wasm";
#else
      "native";
#endif
  std::vector<std::string> cases = {"ABA",        "RNEA",          "CRBA",       "Lagrange", "Hybrid_m0",
                                    "Hybrid_m33", "TestForce_m11", "Step_Euler", "Step_RK4"};
  std::vector<int> humans = {1, 10, 100};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") {
      quick = true;
    } else if ((a == "--cases" || a == "--humans" || a == "--label") && i + 1 < argc) {
      const std::string val = argv[++i];
      if (a == "--cases") cases = split(val);
      else if (a == "--label") label = val;
      else {
        humans.clear();
        for (const auto& h : split(val)) humans.push_back(std::stoi(h));
      }
    } else {
      std::fprintf(stderr, "usage: %s [--quick] [--cases A,B] [--humans 1,10,100] [--label NAME]\n", argv[0]);
      return 2;
    }
  }
  if (quick && humans.size() == 3 && humans[2] == 100) humans = {1, 10};
  const double batch_s = quick ? 0.002 : 0.020;
  const double warmup_s = 0.2;  // (V8's tier-up: see above)
  const int batches = quick ? 3 : 15;

  int failures = 0;
  for (const auto& name : cases)
    for (int K : humans) {
      try {
        auto c = anthrodyn::bench::makeCase(name, K);
        c->run();  // first touch of every buffer, and the reference output
        const double out0 = c->out()[0];
        // Warm-up for warmup_s of wall time: under Node, V8 first runs the module's baseline
        // (Liftoff) code and recompiles hot functions optimised (TurboFan) on background
        // threads, whose CPU time process.cpuUsage() counts; the batches time the optimised code.
        for (const auto w0 = std::chrono::steady_clock::now(); seconds(std::chrono::steady_clock::now() - w0) < warmup_s;)
          c->run();
        long calls = 1;
        for (;;) {  // calibrate: double the batch until it lasts batch_s
          const double t = timeBatch(*c, calls).cpu;
          if (t >= batch_s || calls >= (1L << 30)) break;
          calls = t <= 0 ? calls * 16 : std::max(calls * 2, static_cast<long>(calls * 1.2 * batch_s / t));
        }
        std::vector<double> ns, wall;
        for (int b = 0; b < batches; ++b) {
          const Batch t = timeBatch(*c, calls);
          ns.push_back(t.cpu * 1e9 / static_cast<double>(calls));
          wall.push_back(t.wall * 1e9 / static_cast<double>(calls));
        }
        std::sort(ns.begin(), ns.end());
        std::sort(wall.begin(), wall.end());
        std::printf(
            "{\"label\":\"%s\",\"case\":\"%s\",\"K\":%d,\"dof\":%d,\"ns\":%.1f,\"min_ns\":%.1f,\"wall_ns\":%.1f,\"batches\":%d,"
            "\"calls\":%ld,\"out0\":%.17g}\n",
            label.c_str(), name.c_str(), K, c->dof, ns[ns.size() / 2], ns.front(), wall[wall.size() / 2], batches, calls, out0);
      } catch (const std::exception& e) {
        std::string msg = e.what();
        std::replace(msg.begin(), msg.end(), '"', '\'');
        std::printf("{\"label\":\"%s\",\"case\":\"%s\",\"K\":%d,\"error\":\"%s\"}\n", label.c_str(), name.c_str(), K,
                    msg.c_str());
        ++failures;
      }
      std::fflush(stdout);
    }
  return failures == 0 ? 0 : 1;
}
