// Test helper: a full disk, simulated with RLIMIT_FSIZE in a forked child (the limit holds for
// root too, needs no mount, and leaves the test process unlimited).
#pragma once

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <exception>
#include <functional>
#include <string>

namespace lcagent::testing {

// Runs `f` in a child whose files cannot grow past `bytes` (a write past it fails with EFBIG,
// "File too large", as it would with ENOSPC on a full disk) and returns the what() of the exception
// it throws, or "returned" when it throws nothing. `before_limit` runs in the child first, without
// the limit (opening what the test needs). The child's writes land in the files as they would.
inline std::string ErrorUnderFileSizeLimit(rlim_t bytes, const std::function<void()>& f,
                                           const std::function<void()>& before_limit = {}) {
  int pipefd[2];
  if (pipe(pipefd) != 0) return "pipe failed";
  const pid_t child = fork();
  if (child < 0) return "fork failed";
  if (child == 0) {
    close(pipefd[0]);
    signal(SIGXFSZ, SIG_IGN);  // write(2) then fails with EFBIG instead of killing the process
    std::string msg = "returned";
    try {
      if (before_limit) before_limit();
      const rlimit limit = {bytes, bytes};
      setrlimit(RLIMIT_FSIZE, &limit);
      f();
    } catch (const std::exception& e) {
      msg = e.what();
    }
    if (write(pipefd[1], msg.data(), msg.size()) < 0) _exit(2);
    _exit(0);  // no destructors, no gtest teardown in the child
  }
  close(pipefd[1]);
  std::string msg;
  char buf[4096];
  for (ssize_t n; (n = read(pipefd[0], buf, sizeof(buf))) > 0;) msg.append(buf, static_cast<size_t>(n));
  close(pipefd[0]);
  int status = 0;
  waitpid(child, &status, 0);
  if (!WIFEXITED(status)) return "the child died (signal " + std::to_string(WTERMSIG(status)) + "): " + msg;
  return msg;
}

}  // namespace lcagent::testing
