#include "cli/commands.h"

namespace lcagent::cli {

const std::vector<CommandEntry>& AllCommands() {
  static const std::vector<CommandEntry> commands = {
      {"episode", AddEpisodeCommand},
      {"sparseness", AddSparsenessCommand},
      {"render", AddRenderCommand},
      {"vlm-data", AddVlmDataCommand},
      {"vlm-eval", AddVlmEvalCommand},
      {"vlm-train", AddVlmTrainCommand},
      {"vlm-study", AddVlmStudyCommand},
      {"plan", AddPlanCommand},
      {"train", AddTrainCommand},
      {"curriculum", AddCurriculumCommand},
      {"train-skills", AddTrainSkillsCommand},
      {"run", AddRunCommand},
      {"eval", AddEvalCommand},
      {"bc-probe", AddBcProbeCommand},
      {"demo-video", AddDemoVideoCommand},
      {"imitate", AddImitateCommand},
      {"store", AddStoreCommand},
      {"reproduce", AddReproduceCommand},
      {"report", AddReportCommand},
      {"bench", AddBenchCommand},
  };
  return commands;
}

}  // namespace lcagent::cli
