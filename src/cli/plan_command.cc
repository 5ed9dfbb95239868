// `lcagent plan "<instruction>"`: decomposes a task into sub-goal captions with a planner backend
// (template, t5, http), one caption a line, or one JSON object with --json.
#include <iostream>
#include <memory>

#include "cli/commands.h"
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
  PlannerOptions& o = flags->planner;
  std::string help = "Planner backend:";
  for (const PlannerEntry& e : AllPlanners()) help += std::string(" ") + e.name + " (" + e.summary + ");";
  CLI::Option* backend = sub->add_option("--planner", o.backend, help);
  CLI::Option* model = sub->add_option("--model", o.model_dir, "t5: model directory (config.json, model.safetensors, spiece.model)");
  CLI::Option* url = sub->add_option("--url", o.url, "http: base URL of an OpenAI-compatible server, e.g. http://127.0.0.1:8080/v1");
  CLI::Option* api_model = sub->add_option("--api-model", o.api_model, "http: the model name sent to the server");
  CLI::Option* api = sub->add_option("--api", o.api, "http: completions (few-shot prompt) or chat")->check(CLI::IsMember({"completions", "chat"}));
  CLI::Option* key_env = sub->add_option("--api-key-env", o.api_key_env, "http: environment variable that holds the API key (the key itself is never printed)");
  CLI::Option* timeout = sub->add_option("--timeout", o.timeout_s, "http: seconds per attempt")->check(CLI::PositiveNumber);
  CLI::Option* retries = sub->add_option("--retries", o.retries, "http: extra attempts after a timeout or a 429/5xx")->check(CLI::Range(0, 10));
  CLI::Option* prompt = sub->add_option("--prompt", o.prompt_path, "Prompt template file (default assets/prompts/planner_fewshot.txt)");
  CLI::Option* max_tokens = sub->add_option("--max-new-tokens", o.max_new_tokens, "t5/http: bound on generated tokens")->check(CLI::Range(1, 4096));
  CLI::Option* cache = sub->add_option("--cache", o.cache_path, "Plan cache JSON file (read, and written on a miss)");
  sub->add_option("--config", flags->config, "TOML file whose [planner] table sets defaults for these options")->check(CLI::ExistingFile);
  sub->add_flag("--show-prompt", flags->show_prompt, "Print the few-shot prompt (with the instruction filled in when given) and exit");
  AddJsonFlag(*sub, global);

  sub->callback([flags, &global, backend, model, url, api_model, api, key_env, timeout, retries, prompt,
                 max_tokens, cache] {
    PlannerOptions o = flags->planner;
    if (!flags->config.empty()) {
      // The config sets defaults; flags given on the command line win.
      PlannerOptions from_config;
      ApplyPlannerConfig(flags->config, &from_config);
      const PlannerOptions& f = flags->planner;
      o = from_config;
      if (backend->count()) o.backend = f.backend;
      if (model->count()) o.model_dir = f.model_dir;
      if (url->count()) o.url = f.url;
      if (api_model->count()) o.api_model = f.api_model;
      if (api->count()) o.api = f.api;
      if (key_env->count()) o.api_key_env = f.api_key_env;
      if (timeout->count()) o.timeout_s = f.timeout_s;
      if (retries->count()) o.retries = f.retries;
      if (prompt->count()) o.prompt_path = f.prompt_path;
      if (max_tokens->count()) o.max_new_tokens = f.max_new_tokens;
      if (cache->count()) o.cache_path = f.cache_path;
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
    for (const std::string& u : r.unmapped) std::cerr << "lcagent plan: warning: unmapped output item: " << u << "\n";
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
