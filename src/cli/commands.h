// The registry table of all lcagent subcommands.
#pragma once

#include <vector>

#include "cli/command.h"

namespace lcagent::cli {

// Every subcommand, in --help order.
const std::vector<CommandEntry>& AllCommands();

// Adders, one per subcommand file (cli/<name>_command.cc).
void AddSparsenessCommand(CLI::App& app, const GlobalOptions& global);
void AddRenderCommand(CLI::App& app, const GlobalOptions& global);
void AddBenchCommand(CLI::App& app, const GlobalOptions& global);
void AddEpisodeCommand(CLI::App& app, const GlobalOptions& global);
void AddVlmDataCommand(CLI::App& app, const GlobalOptions& global);
void AddVlmEvalCommand(CLI::App& app, const GlobalOptions& global);
void AddVlmTrainCommand(CLI::App& app, const GlobalOptions& global);
void AddVlmStudyCommand(CLI::App& app, const GlobalOptions& global);
void AddPlanCommand(CLI::App& app, const GlobalOptions& global);
void AddTrainCommand(CLI::App& app, const GlobalOptions& global);
void AddCurriculumCommand(CLI::App& app, const GlobalOptions& global);
void AddTrainSkillsCommand(CLI::App& app, const GlobalOptions& global);
void AddRunCommand(CLI::App& app, const GlobalOptions& global);
void AddEvalCommand(CLI::App& app, const GlobalOptions& global);
void AddBcProbeCommand(CLI::App& app, const GlobalOptions& global);
void AddDemoVideoCommand(CLI::App& app, const GlobalOptions& global);
void AddImitateCommand(CLI::App& app, const GlobalOptions& global);
void AddStoreCommand(CLI::App& app, const GlobalOptions& global);
void AddReproduceCommand(CLI::App& app, const GlobalOptions& global);
void AddReportCommand(CLI::App& app, const GlobalOptions& global);

}  // namespace lcagent::cli
