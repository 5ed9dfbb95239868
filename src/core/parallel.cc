#include "core/parallel.h"

#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace lcagent {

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
      try {
        work(t, failed);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!failure) failure = std::current_exception();
        failed = true;
      }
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

}  // namespace lcagent
