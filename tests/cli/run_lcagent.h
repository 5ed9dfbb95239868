// Helpers of the CLI tests: run a shell command or the lcagent binary, read a run's curve.
#pragma once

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

// A run directory's metrics.csv rows without the five timing columns (collect_s, infer_s, bc_s,
// eval_s, wall_s, the last five), which differ between otherwise identical runs.
inline std::vector<std::string> MetricsCurve(const std::string& run_dir) {
  std::ifstream f(run_dir + "/metrics.csv");
  std::vector<std::string> rows;
  for (std::string line; std::getline(f, line);) {
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    std::string kept;
    for (size_t i = 0; i + 5 < cells.size(); ++i) kept += (i ? "," : "") + cells[i];
    rows.push_back(kept);
  }
  return rows;
}

}  // namespace lcagent::testing
