#include "core/parallel/workers.hpp"

#include <chrono>
#include <stdexcept>
#include <string>

#if defined(__EMSCRIPTEN_PTHREADS__)
#include <emscripten.h>
// Idle Web Workers in Emscripten's preloaded pool (PTHREAD_POOL_SIZE, wasm/CMakeLists.txt):
// a thread started from a worker that never yields to its event loop gets one of these, or
// never starts.
EM_JS(int, anthrodyn_idle_pool_workers, (), { return PThread.unusedWorkers.length; });
#endif

namespace anthrodyn {

namespace {
/// How long a helper polls for the next task before it sleeps: between two tasks of a step
/// (the step's serial part: ~0.1-0.5 ms at 100 humans) a sleeping helper would have to be
/// woken, which can take longer than a part; a helper that misses its part only idles (the
/// caller runs it).
constexpr std::chrono::microseconds kSpinTime{2000};
constexpr int kYieldEvery = 256;  ///< polls between yields of the core to other runnable threads

inline void pause() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}
}  // namespace

Workers::Workers(int threads) : threads_(threads) {
  if (threads < 1 || threads > 64)
    throw std::invalid_argument("Workers: threads must be in [1, 64], got " + std::to_string(threads));
  if (threads > 1 && !available())
    throw std::invalid_argument(
        "Workers: this build has no threads (WebAssembly without -pthread): threads must be 1, got " +
        std::to_string(threads));
#if defined(__EMSCRIPTEN_PTHREADS__)
  const int idle = anthrodyn_idle_pool_workers();
  if (threads - 1 > idle)
    throw std::invalid_argument("Workers: threads = " + std::to_string(threads) + " needs " + std::to_string(threads - 1) +
                                " idle workers of the module's preloaded pool (the factory's threadPool option), it has " +
                                std::to_string(idle));
#endif
  helpers_.reserve(threads - 1);
  for (int k = 1; k < threads; ++k) helpers_.emplace_back([this] { helper(); });
}

Workers::~Workers() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  for (std::thread& t : helpers_) t.join();
}

void Workers::run(Task task, void* ctx) {
  if (threads_ == 1) {
    task(ctx, 0);
    return;
  }
  task_ = task;
  ctx_ = ctx;
  done_.store(0, std::memory_order_relaxed);
  next_.store(1, std::memory_order_release);  // part 0 is this thread's
  {
    std::lock_guard<std::mutex> lock(mutex_);  // a helper about to sleep sees the new generation
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  task(ctx, 0);
  // Parts no helper has claimed yet (one waiting for a core: more threads than free cores)
  // run here, so a busy machine costs at most the single-threaded time.
  for (int part = next_.fetch_add(1, std::memory_order_acq_rel); part < threads_;
       part = next_.fetch_add(1, std::memory_order_acq_rel)) {
    task(ctx, part);
    done_.fetch_add(1, std::memory_order_release);
  }
  for (int k = 1; done_.load(std::memory_order_acquire) != threads_ - 1; ++k) {
    pause();
    if (k % kYieldEvery == 0) std::this_thread::yield();
  }
}

void Workers::helper() {
  unsigned seen = 0;
  for (;;) {
    unsigned g = generation_.load(std::memory_order_acquire);
    const auto until = std::chrono::steady_clock::now() + kSpinTime;
    for (int k = 1; g == seen; ++k) {
      pause();
      if (k % kYieldEvery == 0) {
        std::this_thread::yield();
        if (std::chrono::steady_clock::now() > until) break;
      }
      g = generation_.load(std::memory_order_acquire);
    }
    if (g == seen) {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
      g = generation_.load(std::memory_order_acquire);
    }
    seen = g;
    if (stop_.load(std::memory_order_relaxed)) return;  // (ordered by the generation's acquire)
    // Claim parts until none is left. A claim below threads_ always belongs to the task in
    // progress: run() hands out the parts of a task only after the last one's are all done,
    // and its reset of next_ (release) makes that task's task_ and ctx_ visible here.
    for (int part = next_.fetch_add(1, std::memory_order_acq_rel); part < threads_;
         part = next_.fetch_add(1, std::memory_order_acq_rel)) {
      task_(ctx_, part);
      done_.fetch_add(1, std::memory_order_release);
    }
  }
}

}  // namespace anthrodyn
