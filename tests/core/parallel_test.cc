#include "core/parallel.h"

#include <atomic>
#include <thread>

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

}  // namespace
}  // namespace lcagent
