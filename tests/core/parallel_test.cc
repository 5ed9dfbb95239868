#include "core/parallel.h"

#include <atomic>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"

namespace lcagent {
namespace {

TEST(ParallelTest, RunsEveryWorkerOnce) {
  std::atomic<int> mask{0};
  RunParallel(3, [&](int t, const std::atomic<bool>&) { mask |= 1 << t; });
  EXPECT_EQ(mask.load(), 0b111);
}

TEST(ParallelTest, RethrowsTheFailureAndSignalsTheOthers) {
  std::atomic<bool> other_saw_failure{false};
  EXPECT_THROW(RunParallel(2,
                           [&](int t, const std::atomic<bool>& failed) {
                             if (t == 0) throw Error("worker 0 failed");
                             while (!failed) std::this_thread::yield();
                             other_saw_failure = true;
                           }),
               Error);
  EXPECT_TRUE(other_saw_failure);
}

TEST(ParallelTest, PollsWhileWorkersRun) {
  std::atomic<bool> release{false};
  int polls = 0;
  RunParallel(
      1, [&](int, const std::atomic<bool>&) { while (!release) std::this_thread::yield(); },
      [&] {
        if (++polls == 2) release = true;
      },
      std::chrono::milliseconds(5));
  EXPECT_GE(polls, 2);
}

// Thread t is the same thread in every Run (what an EGL context kept current relies on), and a
// failure in one Run neither kills the threads nor leaks into the next Run.
TEST(WorkerThreadsTest, KeepsEachWorkerOnItsThreadAcrossRuns) {
  WorkerThreads threads(3);
  EXPECT_EQ(threads.size(), 3);
  std::vector<std::thread::id> first(3), later(3);
  threads.Run([&](int t, const std::atomic<bool>&) { first[t] = std::this_thread::get_id(); });
  EXPECT_THROW(threads.Run([&](int t, const std::atomic<bool>& failed) {
                 if (t == 1) throw Error("worker 1 failed");
                 while (!failed) std::this_thread::yield();
               }),
               Error);
  for (int run = 0; run < 20; ++run) {
    std::atomic<int> mask{0};
    threads.Run([&](int t, const std::atomic<bool>& failed) {
      EXPECT_FALSE(failed.load());
      later[t] = std::this_thread::get_id();
      mask |= 1 << t;
    });
    EXPECT_EQ(mask.load(), 0b111);
    EXPECT_EQ(later, first);
  }
  EXPECT_NE(first[0], first[1]);
  EXPECT_NE(first[0], std::this_thread::get_id());
}

}  // namespace
}  // namespace lcagent
