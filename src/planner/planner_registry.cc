#include "planner/planner_registry.h"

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

}  // namespace lcagent
