#include "core/parallel.h"

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace lcagent {
namespace {

// Runs work(t, failed); an exception becomes `failure` (the first one wins) and sets `failed`.
void RunRecordingFailure(const std::function<void(int, const std::atomic<bool>&)>& work, int t,
                         std::atomic<bool>& failed, std::mutex& mu, std::exception_ptr& failure) {
  try {
    work(t, failed);
  } catch (...) {
    std::lock_guard<std::mutex> lock(mu);
    if (!failure) failure = std::current_exception();
    failed = true;
  }
}

}  // namespace

void RunParallel(int threads, const std::function<void(int, const std::atomic<bool>&)>& work,
                 const std::function<void()>& poll, std::chrono::milliseconds poll_every) {
  std::atomic<bool> failed{false};
  std::mutex mu;
  std::condition_variable all_done;
  int running = threads;
  std::exception_ptr failure;
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      RunRecordingFailure(work, t, failed, mu, failure);
      std::lock_guard<std::mutex> lock(mu);
      if (--running == 0) all_done.notify_all();
    });
  }
  {
    std::unique_lock<std::mutex> lock(mu);
    while (running > 0) {
      if (!all_done.wait_for(lock, poll_every, [&] { return running == 0; }) && poll) {
        lock.unlock();
        poll();
        lock.lock();
      }
    }
  }
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);
}

struct WorkerThreads::State {
  std::mutex mu;
  std::condition_variable start, done;
  const std::function<void(int, const std::atomic<bool>&)>* job = nullptr;
  uint64_t generation = 0;  // incremented by each Run; a worker runs the job once per generation
  int remaining = 0;
  bool stop = false;
  std::atomic<bool> failed{false};
  std::exception_ptr failure;
  std::vector<std::thread> threads;

  void Loop(int t) {
    uint64_t seen = 0;
    for (;;) {
      const std::function<void(int, const std::atomic<bool>&)>* work;
      {
        std::unique_lock<std::mutex> lock(mu);
        start.wait(lock, [&] { return stop || generation != seen; });
        if (stop) return;
        seen = generation;
        work = job;
      }
      RunRecordingFailure(*work, t, failed, mu, failure);
      std::lock_guard<std::mutex> lock(mu);
      if (--remaining == 0) done.notify_all();
    }
  }
};

WorkerThreads::WorkerThreads(int threads) : state_(std::make_unique<State>()) {
  if (threads < 1) throw std::invalid_argument("WorkerThreads: at least one thread, got " + std::to_string(threads));
  state_->threads.reserve(threads);
  for (int t = 0; t < threads; ++t) state_->threads.emplace_back([s = state_.get(), t] { s->Loop(t); });
}

WorkerThreads::~WorkerThreads() {
  {
    std::unique_lock<std::mutex> lock(state_->mu);
    state_->done.wait(lock, [&] { return state_->remaining == 0; });
    state_->stop = true;
  }
  state_->start.notify_all();
  for (auto& th : state_->threads) th.join();
}

void WorkerThreads::Run(const std::function<void(int, const std::atomic<bool>&)>& work) {
  State& s = *state_;
  {
    std::lock_guard<std::mutex> lock(s.mu);
    s.job = &work;
    s.failed = false;
    s.failure = nullptr;
    s.remaining = static_cast<int>(s.threads.size());
    ++s.generation;
  }
  s.start.notify_all();
  std::exception_ptr failure;
  {
    std::unique_lock<std::mutex> lock(s.mu);
    s.done.wait(lock, [&] { return s.remaining == 0; });
    failure = s.failure;
    s.job = nullptr;
  }
  if (failure) std::rethrow_exception(failure);
}

int WorkerThreads::size() const { return static_cast<int>(state_->threads.size()); }

}  // namespace lcagent
