// Allocation counters for the no-allocation tests. tests/alloc_counter.cpp, linked once
// into the test executable, replaces the global operator new/delete and, on glibc,
// interposes malloc & co.; this header gives the tests countAllocations().
//
// Two counters:
//  * a replaced global operator new / new[] (all throwing, nothrow and aligned forms);
//  * on glibc, malloc / calloc / realloc / memalign interposed in this executable and
//    forwarded to __libc_*. Eigen allocates dynamic-size storage with std::malloc, not
//    operator new, so the operator-new counter alone would miss an Eigen temporary of
//    dynamic size -- the allocation these tests are most likely to catch.
// Counting is on only inside countAllocations(f); no gtest macro may run inside f
// (gtest itself allocates).
#pragma once

#include <atomic>
#include <cstdlib>  // (defines __GLIBC__)

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#define ANTHRODYN_COUNT_MALLOC 1  // malloc & co. are interposed (not under ASan, which owns malloc)
#else
#define ANTHRODYN_COUNT_MALLOC 0
#endif

extern std::atomic<bool> g_counting;
extern std::atomic<long> g_new_calls;
extern std::atomic<long> g_malloc_calls;

struct Counts {
  long news = 0;
  long mallocs = 0;
};

template <class F>
Counts countAllocations(F&& f) {
  g_new_calls = 0;
  g_malloc_calls = 0;
  g_counting = true;
  f();
  g_counting = false;
  return {g_new_calls.load(), g_malloc_calls.load()};
}
