// A fixed set of worker threads with first-error propagation, shared by every parallel loop.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>

namespace lcagent {

// Runs work(t, failed) for t = 0 .. threads-1, each on its own thread, and waits for all of them.
// `failed` turns true as soon as one worker throws, so long loops can stop early; the first
// exception is rethrown here once every worker has finished. While they run, poll() (if given) is
// called every `poll_every` from the calling thread, e.g. for a progress line.
void RunParallel(int threads, const std::function<void(int t, const std::atomic<bool>& failed)>& work,
                 const std::function<void()>& poll = nullptr,
                 std::chrono::milliseconds poll_every = std::chrono::milliseconds(500));

// Threads that live as long as this object. Run(work) runs work(t, failed) on thread t for
// t = 0 .. size()-1 and waits, with RunParallel's contract (`failed`, first exception rethrown).
// For per-thread state that must not move between threads, such as an EGL context kept current:
// thread t is the same thread in every Run. One Run at a time; not reentrant from a worker.
class WorkerThreads {
 public:
  explicit WorkerThreads(int threads);
  ~WorkerThreads();  // waits for a running job, then joins
  WorkerThreads(const WorkerThreads&) = delete;
  WorkerThreads& operator=(const WorkerThreads&) = delete;

  void Run(const std::function<void(int t, const std::atomic<bool>& failed)>& work);
  int size() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace lcagent
