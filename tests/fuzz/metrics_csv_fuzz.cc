// Fuzz target: a run's metrics.csv as `--resume` reads it back (RoundLoop::Restore): the rows up
// to the checkpoint's round through RunDirectory::MetricsUpTo (core/run_directory.h), each parsed
// by its column names with ParseMetricsRow (agent/round_metrics.h), rows under an older header
// rewritten. The first input byte picks the checkpoint's round and a task or a skill run's
// columns; the rest is the file.
#include <cstdint>
#include <string>
#include <vector>

#include "agent/round_metrics.h"
#include "core/run_directory.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  if (size == 0) return 0;
  const int round = data[0] & 7;
  agent::MetricsColumns columns;
  if (data[0] & 8) columns.goal_slugs = {"grasp_red", "red_on_blue"};
  const RunDirectory dir(fuzz::ScratchDir(), RunKind{"run directory", "lcagent train"});
  fuzz::ScratchFile(run_file::kMetrics, data + 1, size - 1);
  const std::string header = agent::MetricsCsvHeader(columns), source = dir.path(run_file::kMetrics);
  return fuzz::Refusing([&] {
    RunDirectory::MetricsUpgrade upgrade;
    upgrade.accepts = [&](const std::string& old) { return agent::MetricsHeaderReadable(old, columns); };
    upgrade.rewrite = [&](const std::string& old, const std::string& row) {
      return agent::MetricsCsvRow(agent::ParseMetricsRow(old, row, columns, source), columns);
    };
    std::vector<agent::RoundMetrics> parsed;
    const std::vector<std::string> kept = dir.MetricsUpTo(
        round, header,
        [&](const std::string& file_header, const std::string& line) {
          parsed.push_back(agent::ParseMetricsRow(file_header, line, columns, source));
          return parsed.back().round;
        },
        /*read_only=*/data[0] & 16, upgrade);
    fuzz::Check(!kept.empty() && kept.size() <= parsed.size(), "the rows kept were parsed, the checkpoint's among them");
    // What resume keeps is in this run's format: every kept row reads under the current header.
    for (const std::string& row : kept) {
      fuzz::Must("a kept row reads under the current header", [&] { agent::ParseMetricsRow(header, row, columns, source); });
    }
  });
}
