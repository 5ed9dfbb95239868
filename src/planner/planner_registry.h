// The registry of planner backends ({name, factory} rows) and the options they read.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "planner/plan_cache.h"
#include "planner/planner.h"

namespace lcagent {

// Everything a backend may need; each reads only its own fields. Also the [planner] table of a
// TOML config file (same key names).
struct PlannerOptions {
  std::string backend = "template";  // registry name: template, t5, http
  std::string prompt_path;           // few-shot prompt (t5, http); "" = assets/prompts/planner_fewshot.txt
  std::string model_dir;             // t5: config.json + model.safetensors + spiece.model
  int max_new_tokens = 128;          // t5, http: bound on generated tokens
  std::string url = "http://127.0.0.1:8080/v1";  // http: base URL of an OpenAI-compatible server
  std::string api = "completions";   // http: "completions" or "chat"
  std::string api_model;             // http: the "model" field of the request
  std::string api_key_env = "LCAGENT_API_KEY";  // http: env var holding the key (never logged)
  double timeout_s = 60.0;           // http: connect/read timeout per attempt
  int retries = 2;                   // http: extra attempts after a timeout, 429 or 5xx
  std::string cache_path;            // plan cache file; "" = in memory only
};

// Builds a backend from options; throws lcagent::Error on bad options or missing files.
using PlannerFactory = std::unique_ptr<Planner> (*)(const PlannerOptions& options);

// One registry row.
struct PlannerEntry {
  const char* name;     // value of --planner / [planner] backend
  const char* summary;  // one line for --help
  PlannerFactory make;
};

// All backends, the default first.
const std::vector<PlannerEntry>& AllPlanners();

// The backend named options.backend (throws lcagent::Error listing the names when unknown).
std::unique_ptr<Planner> MakePlanner(const PlannerOptions& options);

// MakePlanner wrapped in a CachedPlanner: `cache` when given (shared between planners/threads),
// else a new PlanCache on options.cache_path. What the agent and the CLI use.
std::unique_ptr<CachedPlanner> MakeCachedPlanner(const PlannerOptions& options,
                                                 std::shared_ptr<PlanCache> cache = nullptr);

// Overrides `options` with the keys of the [planner] table of a TOML file (absent keys keep their
// values; unknown keys and wrong types are errors naming the key and the file).
void ApplyPlannerConfig(const std::string& toml_path, PlannerOptions* options);

}  // namespace lcagent
