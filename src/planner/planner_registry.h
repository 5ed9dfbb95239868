// The registry of planner backends ({name, factory} rows) and the options they read.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/config_fields.h"
#include "planner/plan_cache.h"
#include "planner/planner.h"

namespace lcagent {

// Everything a backend may need; each reads only its own fields. Its field list (VisitFields) is the
// [planner] table of a TOML config file, the "planner" object of a run's config.json and the flags
// of `lcagent plan`.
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

// The field list of PlannerOptions (core/config_fields.h). The keys are the flag names of `plan`
// (model, prompt, cache); run configs written before the list existed spelled "model" "model_dir".
template <class V>
void VisitFields(PlannerOptions& o, V&& v) {
  v("backend", o.backend, "registry name: template, t5, http", {"planner"});
  v("prompt", o.prompt_path, "Prompt template file (default assets/prompts/planner_fewshot.txt)");
  v("model", o.model_dir, "t5: model directory (config.json, model.safetensors, spiece.model)", {nullptr, "model_dir"});
  v("max_new_tokens", o.max_new_tokens, "t5/http: bound on generated tokens");
  v("url", o.url, "http: base URL of an OpenAI-compatible server, e.g. http://127.0.0.1:8080/v1");
  v("api", o.api, "http: completions (few-shot prompt) or chat");
  v("api_model", o.api_model, "http: the model name sent to the server");
  v("api_key_env", o.api_key_env, "http: environment variable that holds the API key (the key itself is never printed)");
  v("timeout_s", o.timeout_s, "http: seconds per attempt", {"timeout"});
  v("retries", o.retries, "http: extra attempts after a timeout or a 429/5xx");
  v("cache", o.cache_path, "Plan cache JSON file (read, and written on a miss)");
}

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
// values; unknown keys and wrong types are errors naming the key and the file). Keys: VisitFields.
void ApplyPlannerConfig(const std::string& toml_path, PlannerOptions* options);

}  // namespace lcagent
