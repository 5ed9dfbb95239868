#include "planner/planner_registry.h"

#include <toml++/toml.h>

#include "core/config_toml.h"
#include "core/error.h"
#include "planner/http_planner.h"
#include "planner/t5_planner.h"
#include "planner/template_planner.h"

namespace lcagent {
namespace {

std::unique_ptr<Planner> MakeTemplate(const PlannerOptions&) { return std::make_unique<TemplatePlanner>(); }

}  // namespace

const std::vector<PlannerEntry>& AllPlanners() {
  static const std::vector<PlannerEntry> planners = {
      {"template", "built-in stacking grammar with paraphrases (no model)", MakeTemplate},
      {"t5", "native FLAN-T5 with the few-shot prompt (--model DIR)", MakeT5Planner},
      {"http", "OpenAI-compatible server: llama.cpp, vLLM, Ollama (--url, --api-model)", MakeHttpPlanner},
  };
  return planners;
}

std::unique_ptr<Planner> MakePlanner(const PlannerOptions& options) {
  std::string names;
  for (const PlannerEntry& e : AllPlanners()) {
    if (options.backend == e.name) return e.make(options);
    names += names.empty() ? e.name : std::string(", ") + e.name;
  }
  throw Error("unknown planner backend '" + options.backend + "'; choose one of: " + names);
}

std::unique_ptr<CachedPlanner> MakeCachedPlanner(const PlannerOptions& options, std::shared_ptr<PlanCache> cache) {
  if (!cache) cache = std::make_shared<PlanCache>(options.cache_path);
  return std::make_unique<CachedPlanner>(MakePlanner(options), std::move(cache));
}

void ApplyPlannerConfig(const std::string& toml_path, PlannerOptions* options) {
  toml::table root;
  try {
    root = toml::parse_file(toml_path);
  } catch (const toml::parse_error& e) {
    throw Error("config '" + toml_path + "': " + std::string(e.description()));
  }
  // Only the [planner] table is this file's for the planner's options: another table (a [train]
  // meant for lcagent train) or a top-level key would otherwise be ignored without a word.
  for (const auto& [key, value] : root) {
    if (key.str() != "planner") {
      throw Error("config '" + toml_path + "': unknown " + (value.is_table() ? "table [" : "key '") +
                  std::string(key.str()) + (value.is_table() ? "]" : "'") +
                  "; this command reads only the [planner] table");
    }
  }
  const toml::table* t = root["planner"].as_table();
  if (!t) return;
  FieldsFromToml(*t, *options, "config '" + toml_path + "'", "planner.");
}

}  // namespace lcagent
