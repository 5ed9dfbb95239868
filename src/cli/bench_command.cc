// `lcagent bench <target>`: end-to-end speed figures, one registry row per target.
#include "cli/bench_targets.h"
#include "cli/commands.h"

namespace lcagent::cli {

nlohmann::json SpreadJson(const Spread& s) { return {{"min", s.min}, {"median", s.median}, {"max", s.max}}; }

const std::vector<CommandEntry>& AllBenchTargets() {
  static const std::vector<CommandEntry> targets = {
      {"env", AddBenchEnvTarget},
      {"planner", AddBenchPlannerTarget},
      {"vlm", AddBenchVlmTarget},
      {"policy", AddBenchPolicyTarget},
      {"train", AddBenchTrainTarget},
      {"store", AddBenchStoreTarget},
  };
  return targets;
}

void AddBenchCommand(CLI::App& app, const GlobalOptions& global) {
  std::string names;
  for (const CommandEntry& t : AllBenchTargets()) names += std::string(names.empty() ? "" : ", ") + t.name;
  CLI::App* bench = app.add_subcommand("bench", "Measure speed: " + names);
  bench->require_subcommand(1);
  for (const CommandEntry& t : AllBenchTargets()) t.add(*bench, global);
}

}  // namespace lcagent::cli
