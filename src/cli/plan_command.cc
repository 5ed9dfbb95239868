// `lcagent plan "<instruction>"`: decomposes a task into sub-goal captions with a planner backend
// (template, t5, http), one caption a line, or one JSON object with --json.
#include <iostream>
#include <memory>

#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "cli/config_flags.h"
#include "core/error.h"
#include "planner/planner_registry.h"
#include "planner/prompt.h"

namespace lcagent::cli {
namespace {

// Flags of `plan`; options given on the command line override the config file's [planner] table.
struct PlanFlags {
  std::string instruction;
  std::string config;
  bool show_prompt = false;
  PlannerOptions planner;
};

std::string BackendNames() {
  std::string names;
  for (const PlannerEntry& e : AllPlanners()) names += (names.empty() ? "" : "|") + std::string(e.name);
  return names;
}

}  // namespace

void AddPlanCommand(CLI::App& app, const GlobalOptions& global) {
  auto flags = std::make_shared<PlanFlags>();
  CLI::App* sub = app.add_subcommand("plan", "Decompose an instruction into sub-goal captions (the LLM planner)");
  sub->add_option("instruction", flags->instruction, "The task, e.g. \"Stack the red object on the blue object\"");
  // One flag per planner option, from its field list (planner_registry.h VisitFields).
  auto fields = std::make_shared<FieldFlags>(*sub, flags->planner);
  std::string help = "Planner backend:";
  for (const PlannerEntry& e : AllPlanners()) help += std::string(" ") + e.name + " (" + e.summary + ");";
  (*fields)["backend"]->description(help);
  (*fields)["api"]->check(CLI::IsMember({"completions", "chat"}));
  (*fields)["timeout_s"]->check(CLI::PositiveNumber);
  (*fields)["retries"]->check(CLI::Range(0, 10));
  (*fields)["max_new_tokens"]->check(CLI::Range(1, 4096));
  sub->add_option("--config", flags->config, "TOML file whose [planner] table sets defaults for these options")->check(CLI::ExistingFile);
  sub->add_flag("--show-prompt", flags->show_prompt, "Print the few-shot prompt (with the instruction filled in when given) and exit");
  AddJsonFlag(*sub, global);

  sub->callback([flags, fields, &global] {
    PlannerOptions o = flags->planner;
    if (!flags->config.empty()) {
      // The config sets defaults; flags given on the command line win.
      o = PlannerOptions{};
      ApplyPlannerConfig(flags->config, &o);
      fields->ApplyGiven(o);
    }
    if (flags->show_prompt) {
      const PromptTemplate t = LoadPromptTemplate(o.prompt_path);
      const std::string text = flags->instruction.empty() ? t.text : RenderPrompt(t, flags->instruction);
      PrintResult(global, {{"prompt", text}, {"source", t.source}}, text);
      return;
    }
    if (flags->instruction.empty()) {
      throw Error("the instruction is empty; give one, e.g. lcagent plan \"Stack the red object on the blue "
                  "object\" (backends: " + BackendNames() + ")");
    }
    const std::unique_ptr<CachedPlanner> planner = MakeCachedPlanner(o);
    const PlanResult r = planner->Plan(flags->instruction);
    for (const std::string& u : r.unmapped) spdlog::warn("unmapped output item: {}", u);
    nlohmann::json subgoals = nlohmann::json::array();
    std::string human;
    for (const Caption& c : r.subgoals) {
      subgoals.push_back(CaptionText(c));
      human += CaptionText(c) + "\n";
    }
    PrintResult(global,
                {{"instruction", flags->instruction},
                 {"backend", r.backend},
                 {"model", r.model},
                 {"subgoals", subgoals},
                 {"raw_text", r.raw_text},
                 {"unmapped", r.unmapped},
                 {"cached", planner->last_was_hit()}},
                human);
  });
}

}  // namespace lcagent::cli
