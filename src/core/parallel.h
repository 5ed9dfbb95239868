// A fixed set of worker threads with first-error propagation, shared by every parallel loop.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>

namespace lcagent {

// Runs work(t, failed) for t = 0 .. threads-1, each on its own thread, and waits for all of them.
// `failed` turns true as soon as one worker throws, so long loops can stop early; the first
// exception is rethrown here once every worker has finished. While they run, poll() (if given) is
// called every `poll_every` from the calling thread, e.g. for a progress line.
void RunParallel(int threads, const std::function<void(int t, const std::atomic<bool>& failed)>& work,
                 const std::function<void()>& poll = nullptr,
                 std::chrono::milliseconds poll_every = std::chrono::milliseconds(500));

}  // namespace lcagent
