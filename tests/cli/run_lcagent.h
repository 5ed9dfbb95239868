// Helpers of the CLI tests: run a shell command or the lcagent binary, read a run's curve.
#pragma once

#include "metrics_curve.h"  // MetricsCurve, for the tests that compare runs

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace lcagent::testing {

// What a command printed and how it exited.
struct RunResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr interleaved when merged, else stdout only
};

// Runs `cmd` with /bin/sh and captures stdout (and stderr when `merge`).
inline RunResult RunShell(const std::string& cmd, bool merge = true) {
  RunResult r;
  FILE* p = popen((cmd + (merge ? " 2>&1" : " 2>/dev/null")).c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Runs the lcagent binary under test with `args` (and environment assignments `env`).
inline RunResult RunLcagent(const std::string& args, const std::string& env = "", bool merge = true) {
  return RunShell(env + " " + LCAGENT_BINARY + " " + args, merge);
}

}  // namespace lcagent::testing
