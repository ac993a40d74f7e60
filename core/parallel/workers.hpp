// Workers: a fixed set of threads that run one task split into parts (docs/benchmarks.md,
// "Threads"). The O(N) recursions process a scene one group of whole trees (Data::groups,
// one human) at a time, and groups share nothing but read-only inputs and disjoint output
// entries, so aba, hybridDynamics and the ground cull split the groups into contiguous
// ranges, one per thread (forEachPart), each range with its own scratch (Data::scratchOf).
//
// The caller's thread runs part 0; the helper threads claim parts 1..threads-1 one at a
// time, and parts still unclaimed when the caller is done it runs itself (a helper waiting
// for a core then costs no more than running single-threaded); run() returns when all parts
// are done. Each part runs exactly once, on some thread: a part's scratch belongs to the
// part, not to a thread. Helpers spin a little before they sleep, since the next task of a
// step usually comes within microseconds. A build without threads (WebAssembly without
// -pthread) has only Workers(1), which runs everything on the calling thread.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace anthrodyn {

class Workers {
 public:
  /// Does this build have threads? (false: a WebAssembly build without -pthread)
  static constexpr bool available() {
#if defined(__EMSCRIPTEN__) && !defined(__EMSCRIPTEN_PTHREADS__)
    return false;
#else
    return true;
#endif
  }
  /// threads in [1, 64], the calling thread included; threads > 1 needs available().
  /// Starts threads - 1 helper threads (allocates); throws std::invalid_argument otherwise.
  explicit Workers(int threads);
  ~Workers();
  Workers(const Workers&) = delete;
  Workers& operator=(const Workers&) = delete;

  int threads() const { return threads_; }
  using Task = void (*)(void* ctx, int part);
  /// task(ctx, part) once for every part in [0, threads()), part 0 on this thread; returns
  /// when all are done. One caller at a time; a task must not throw. No allocation.
  void run(Task task, void* ctx);

 private:
  void helper();
  int threads_;
  std::vector<std::thread> helpers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<unsigned> generation_{0};  ///< +1 per run(): the helpers' signal to start
  std::atomic<int> next_{0};             ///< the next part to claim (>= threads_: none left)
  std::atomic<int> done_{0};             ///< parts 1.. of the current task finished
  Task task_ = nullptr;
  void* ctx_ = nullptr;
  std::atomic<bool> stop_{false};
};

/// f(begin, end, part) over [0, n) cut into contiguous ranges, one per thread of `workers`
/// (part 0 on the calling thread; ranges differ in length by at most one). With no workers,
/// one thread or n < 2: f(0, n, 0) here. No allocation.
template <class F>
void forEachPart(Workers* workers, int n, F&& f) {
  const int parts = workers ? std::min(workers->threads(), n) : 1;
  if (parts <= 1) {
    f(0, n, 0);
    return;
  }
  struct Ctx {
    F* f;
    int n, parts;
  } ctx{&f, n, parts};
  workers->run(
      [](void* c, int part) {
        const Ctx& x = *static_cast<Ctx*>(c);
        if (part >= x.parts) return;
        const int begin = static_cast<int>(static_cast<long long>(x.n) * part / x.parts);
        const int end = static_cast<int>(static_cast<long long>(x.n) * (part + 1) / x.parts);
        (*x.f)(begin, end, part);
      },
      &ctx);
}

}  // namespace anthrodyn
