// Starting lcagent's and Python's child processes: the one fork/exec of the reproduce layer, for
// the runner's jobs and the report writer.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace lcagent::reproduce {

struct ChildSpec {
  std::vector<std::string> argv;  // argv[0] is looked up on PATH when it has no '/'
  std::vector<std::string> env;   // "NAME=value" set in the child (replacing an inherited NAME)
  std::string stdout_path;        // "" inherits stdout; else truncated and written
  std::string stderr_path;        // "" inherits stderr; else appended to
  bool die_with_parent = false;   // PR_SET_PDEATHSIG: a kill -9 of this process ends the child
};

// Starts the child and returns its pid; throws lcagent::Error naming a file it cannot open or a
// failed fork. An exec that fails exits the child with 127 and a line on its stderr.
pid_t StartChild(const ChildSpec& spec);

// Waits for the child (retrying on EINTR) and returns its wait status; throws lcagent::Error on a
// failed waitpid.
int WaitChild(pid_t pid);

}  // namespace lcagent::reproduce
