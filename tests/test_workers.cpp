// Workers (core/parallel/workers.hpp) and the Simulator's threads (Simulator::setThreads):
// every part runs once per task, the ranges of forEachPart cover [0, n) once, and a
// threaded step gives the single-threaded step's state and torques bit for bit (the groups
// are independent; each thread has its own scratch) and the same contacts, without allocating.
#include <gtest/gtest.h>

#include <atomic>
#include <tuple>
#include <thread>
#include <vector>

#include "core/parallel/workers.hpp"
#include "core/sim/scenarios.hpp"
#include "core/sim/scene.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/lying_heap.hpp"

namespace anthrodyn {
namespace {

TEST(Workers, RejectsBadThreadCounts) {
  for (int bad : {0, -1, 65}) {
    try {
      Workers w(bad);
      FAIL() << "accepted threads = " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("threads must be in [1, 64], got " + std::to_string(bad)), std::string::npos)
          << e.what();
    }
  }
}

TEST(Workers, ForEachPartCoversEveryIndexOnceInContiguousRanges) {
  for (int threads : {1, 2, 3, 4}) {
    Workers w(threads);
    for (int n : {0, 1, 2, 3, 5, 7, 100}) {
      std::vector<int> hits(n, 0), part_of(n, -1);
      std::vector<std::thread::id> ran_on(threads);
      forEachPart(&w, n, [&](int b, int e, int part) {
        for (int k = b; k < e; ++k) {
          ++hits[k];
          part_of[k] = part;
        }
        ran_on[part] = std::this_thread::get_id();
      });
      for (int k = 0; k < n; ++k) EXPECT_EQ(hits[k], 1) << "threads " << threads << " n " << n << " index " << k;
      for (int k = 1; k < n; ++k) EXPECT_LE(part_of[k - 1], part_of[k]) << "ranges out of order";
      const int parts = std::max(1, std::min(threads, n));
      if (n > 0) {
        EXPECT_EQ(part_of[n - 1], parts - 1) << "threads " << threads << " n " << n;
      }
      EXPECT_EQ(ran_on[0], std::this_thread::get_id()) << "part 0 runs on the caller";
    }
  }
}

TEST(Workers, ManyTasksInARowRunEveryPartOnce) {
  // The helpers spin, then sleep: tasks back to back and with pauses between them.
  Workers w(3);
  std::atomic<long> sum{0};
  const int tasks = 20000;
  for (int t = 0; t < tasks; ++t) {
    forEachPart(&w, 3, [&](int b, int, int) { sum += b + 1; });
    if (t % 5000 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(sum.load(), static_cast<long>(tasks) * 6);  // parts 0, 1, 2 -> 1 + 2 + 3
}

TEST(Workers, HelpersTakePartsWhileTheCallerIsBusy) {
  // Part 0 keeps the caller busy until part 1 has started (or 50 ms have passed): a helper
  // must have claimed part 1 by then; a part nobody claimed would run on the caller, after.
  Workers w(2);
  int on_helper = 0;
  for (int t = 0; t < 20; ++t) {
    std::atomic<bool> started{false};
    std::thread::id part1;
    forEachPart(&w, 2, [&](int, int, int part) {
      if (part == 1) {
        part1 = std::this_thread::get_id();
        started = true;
        return;
      }
      const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
      while (!started && std::chrono::steady_clock::now() < end) std::this_thread::yield();
    });
    on_helper += part1 != std::this_thread::get_id();
  }
  EXPECT_GE(on_helper, 15) << "of 20 tasks, part 1 ran on a helper thread in " << on_helper;
}

/// state after `steps` steps of scenario `name` with K humans on `threads` threads
struct StepResult {
  VecX q, v, tau, qdd;
  std::vector<double> contacts;  ///< the recorded contacts: body, other, point, normal force, friction
};
std::vector<double> contactList(const Simulator& sim) {
  std::vector<double> c;
  for (int k = 0; k < sim.contactCount(); ++k) {
    const Contact& x = sim.contacts()[k];
    c.insert(c.end(), {double(x.body), double(x.other), x.point.x(), x.point.y(), x.point.z(), x.normal_force,
                       x.friction.x(), x.friction.y(), x.friction.z()});
  }
  for (const FootLoad& f : sim.footLoads()) c.insert(c.end(), {f.force.x(), f.force.y(), f.force.z(), f.cop.x(), f.cop.y()});
  return c;
}
StepResult run(const std::string& name, int K, Algorithm alg, int threads, int steps) {
  auto sim = makeScenario(name, K, alg);
  sim->setThreads(threads);
  sim->step(steps);
  return {sim->q(), sim->v(), sim->jointTorques(), sim->acceleration(), contactList(*sim)};
}

void expectSameBits(const StepResult& a, const StepResult& b, const std::string& what) {
  ASSERT_EQ(a.q.size(), b.q.size());
  for (int k = 0; k < a.q.size(); ++k) ASSERT_EQ(a.q[k], b.q[k]) << what << ": q[" << k << "]";
  for (int k = 0; k < a.v.size(); ++k) ASSERT_EQ(a.v[k], b.v[k]) << what << ": v[" << k << "]";
  for (int k = 0; k < a.tau.size(); ++k) ASSERT_EQ(a.tau[k], b.tau[k]) << what << ": tau[" << k << "]";
  for (int k = 0; k < a.qdd.size(); ++k) ASSERT_EQ(a.qdd[k], b.qdd[k]) << what << ": qdd[" << k << "]";
  ASSERT_EQ(a.contacts.size(), b.contacts.size()) << what << ": contacts";
  for (size_t k = 0; k < a.contacts.size(); ++k) ASSERT_EQ(a.contacts[k], b.contacts[k]) << what << ": contact entry " << k;
}

TEST(SimulatorThreads, ThreadedStepsAreBitIdentical) {
  // stand: hybrid dynamics (every joint angle-controlled) on the ground (the cull's kinematics);
  // free: ABA in weightlessness; squat-jump: take-off and landing; 5 humans over 2 and 3 threads
  // (uneven ranges).
  for (const char* name : {"stand", "free", "squat-jump"}) {
    const StepResult one = run(name, 5, Algorithm::ABA, 1, 400);
    for (int threads : {2, 3})
      expectSameBits(one, run(name, 5, Algorithm::ABA, threads, 400), std::string(name) + " threads " + std::to_string(threads));
  }
}

TEST(SimulatorThreads, HeapWithBodyContactsIsBitIdentical) {
  // 6 humans in crossed layers falling onto the ground and each other (body collision: the
  // segment pairs stay on the caller, the ground contacts go by group): 800 steps of 0.5 ms.
  auto runHeap = [](int threads) {
    auto sim = test::lyingHeap(6, 2, true, IntegratorType::SemiImplicitEuler);
    sim->setThreads(threads);
    sim->step(800);
    int ground = 0, segments = 0;
    for (int k = 0; k < sim->contactCount(); ++k) ++(sim->contacts()[k].other >= 0 ? segments : ground);
    return std::make_tuple(StepResult{sim->q(), sim->v(), sim->jointTorques(), sim->acceleration(), contactList(*sim)}, ground, segments);
  };
  const auto one = runHeap(1), two = runHeap(2);
  EXPECT_GT(std::get<1>(one), 0) << "the heap should be touching the ground";
  EXPECT_GT(std::get<2>(one), 0) << "and itself";
  EXPECT_EQ(std::get<1>(one), std::get<1>(two));
  EXPECT_EQ(std::get<2>(one), std::get<2>(two));
  expectSameBits(std::get<0>(one), std::get<0>(two), "heap threads 2");
}

TEST(SimulatorThreads, SurviveRebuildsAndSceneChanges) {
  auto sim = makeScenario("stand", 4);
  sim->setThreads(2);
  EXPECT_EQ(sim->threads(), 2);
  sim->step(10);
  sim->setControl(sim->dofIndex("h2/r_knee_flexion"), ControlMode::Locked);  // rebuilds the reduced model
  sim->step(10);
  EXPECT_EQ(sim->threads(), 2);
  auto ref = makeScenario("stand", 4);
  ref->step(10);
  ref->setControl(ref->dofIndex("h2/r_knee_flexion"), ControlMode::Locked);
  ref->step(10);
  expectSameBits({ref->q(), ref->v(), ref->jointTorques(), ref->acceleration(), contactList(*ref)},
                 {sim->q(), sim->v(), sim->jointTorques(), sim->acceleration(), contactList(*sim)}, "after a lock");

  Scene scene;
  scene.simulator().setThreads(3);
  scene.setHumanCount(4);  // a new Simulator: the threads carry over
  EXPECT_EQ(scene.simulator().threads(), 3);
  scene.runScenario("stand");
  EXPECT_EQ(scene.simulator().threads(), 3);
  scene.simulator().setThreads(1);
  EXPECT_EQ(scene.simulator().threads(), 1);
}

TEST(SimulatorThreads, BadCountIsRefusedAndKeepsTheThreads) {
  auto sim = makeScenario("stand", 2);
  sim->setThreads(2);
  EXPECT_THROW(sim->setThreads(0), std::invalid_argument);
  EXPECT_THROW(sim->setThreads(100), std::invalid_argument);
  EXPECT_EQ(sim->threads(), 2);
  sim->step(5);  // still steps
}

TEST(SimulatorThreads, ThreadedStepDoesNotAllocate) {
  auto sim = makeScenario("stand", 6);
  sim->setThreads(3);
  sim->step(20);  // (first steps may size buffers)
  const Counts c = countAllocations([&] { sim->step(50); });
  EXPECT_EQ(c.news, 0);
  EXPECT_EQ(c.mallocs, 0);
}

}  // namespace
}  // namespace anthrodyn
