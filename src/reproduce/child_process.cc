#include "reproduce/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "core/error.h"

extern char** environ;

namespace lcagent::reproduce {

pid_t StartChild(const ChildSpec& spec) {
  // Everything the child needs is made before the fork: between fork and exec only
  // async-signal-safe calls are allowed (the parent may have threads).
  std::vector<std::string> argv_owned = spec.argv, env_owned;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    bool replaced = false;
    for (const std::string& set : spec.env)
      replaced |= entry.compare(0, set.find('=') + 1, set, 0, set.find('=') + 1) == 0;
    if (!replaced) env_owned.push_back(entry);
  }
  env_owned.insert(env_owned.end(), spec.env.begin(), spec.env.end());
  std::vector<char*> argv, envp;
  for (std::string& a : argv_owned) argv.push_back(a.data());
  argv.push_back(nullptr);
  for (std::string& e : env_owned) envp.push_back(e.data());
  envp.push_back(nullptr);
  auto open_or_throw = [](const std::string& path, int flags) {
    if (path.empty()) return -1;
    const int fd = ::open(path.c_str(), flags | O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw Error(fmt::format("cannot open {}: {}", path, std::strerror(errno)));
    return fd;
  };
  const int out = open_or_throw(spec.stdout_path, O_TRUNC);
  int err = -1;
  try {
    err = open_or_throw(spec.stderr_path, O_APPEND);
  } catch (...) {
    if (out >= 0) ::close(out);
    throw;
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    if (out >= 0) ::close(out);
    if (err >= 0) ::close(err);
    throw Error(fmt::format("fork failed: {}", std::strerror(e)));
  }
  if (pid == 0) {
    if (spec.die_with_parent) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);  // the parent died before the prctl
    }
    if (out >= 0) ::dup2(out, 1);
    if (err >= 0) ::dup2(err, 2);
    ::execvpe(argv[0], argv.data(), envp.data());
    const char msg[] = "cannot start a child process: exec failed\n";
    (void)!::write(2, msg, sizeof(msg) - 1);
    ::_exit(127);
  }
  if (out >= 0) ::close(out);
  if (err >= 0) ::close(err);
  return pid;
}

int WaitChild(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw Error(fmt::format("waitpid failed: {}", std::strerror(errno)));
  }
  return status;
}

}  // namespace lcagent::reproduce
