// A run's metrics.csv as the rows two runs of the same seed must share: without the timing
// columns (every column whose name ends in "_s": phases, actor-seconds, wall clock), which differ
// between otherwise identical runs, and without the columns named in `also_drop`.
#pragma once

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace lcagent::testing {

inline std::vector<std::string> MetricsCurve(const std::string& run_dir, const std::vector<std::string>& also_drop = {}) {
  std::ifstream f(run_dir + "/metrics.csv");
  std::vector<std::string> rows;
  std::vector<bool> keep;
  for (std::string line; std::getline(f, line);) {
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (keep.empty()) {  // the header
      for (const std::string& name : cells) {
        const bool timing = name.size() > 2 && name.compare(name.size() - 2, 2, "_s") == 0;
        keep.push_back(!timing && std::find(also_drop.begin(), also_drop.end(), name) == also_drop.end());
      }
    }
    std::string kept;
    for (size_t i = 0; i < cells.size(); ++i) {
      if (i < keep.size() && keep[i]) kept += (kept.empty() ? "" : ",") + cells[i];
    }
    rows.push_back(kept);
  }
  return rows;
}

}  // namespace lcagent::testing
