// The one-writer lock of a store directory: flock(2) on a LOCK file, with the holder's pid written
// in it for the message a second writer gets. The kernel drops an flock when its last descriptor
// closes, so a killed writer never leaves a stale lock (the pid text may stay; it means nothing
// without the lock). Two open() calls conflict even in one process; a fork()ed child shares its
// parent's lock (same open file description) until both have closed it.
#pragma once

#include <string>

namespace lcagent::store {

class StoreLock {
 public:
  // Creates `lock_path` if missing, takes an exclusive flock without waiting and writes this
  // process's pid into it. Throws lcagent::Error "<what> is being written by pid N; wait for it or
  // use another store" when another holder has it, or naming the path and reason on I/O errors.
  static StoreLock Acquire(const std::string& lock_path, const std::string& what);

  // Takes over the other's lock; the moved-from one holds none.
  StoreLock(StoreLock&& other) noexcept;
  // Releases this lock, then takes over the other's.
  StoreLock& operator=(StoreLock&& other) noexcept;
  StoreLock(const StoreLock&) = delete;
  StoreLock& operator=(const StoreLock&) = delete;
  // Clears the pid and releases the lock.
  ~StoreLock();

 private:
  explicit StoreLock(int fd) : fd_(fd) {}
  void Release();
  int fd_ = -1;
};

}  // namespace lcagent::store
