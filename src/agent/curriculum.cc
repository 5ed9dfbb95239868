#include "agent/curriculum.h"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/files.h"
#include "core/run_directory.h"
#include "core/text.h"

namespace lcagent::agent {
namespace {

namespace fs = std::filesystem;

nlohmann::json SpecJson(const CurriculumSpec& spec) {
  AgentConfig base = spec.base;
  base.task.clear();
  base.store.clear();
  return {{"tasks", spec.tasks}, {"store", fs::absolute(spec.store).lexically_normal().string()},
          {"reuse", spec.reuse}, {"base", AgentConfigToJson(base)}};
}

CurriculumTaskResult Summarize(const std::string& task, const std::string& dir, const CollectInferRun& run) {
  CurriculumTaskResult r;
  r.task = task;
  r.dir = dir;
  const auto& h = run.history();
  r.success_before = h.front().eval_success;
  r.final_success = h.back().eval_success;
  r.env_steps = h.back().env_steps;
  for (const RoundMetrics& m : h) {
    if (r.steps_to_50 < 0 && m.eval_success >= 0.5) r.steps_to_50 = m.env_steps;
    if (r.steps_to_90 < 0 && m.eval_success >= 0.9) r.steps_to_90 = m.env_steps;
  }
  const fs::path ex = fs::path(dir) / run_file::kExtraction;
  if (fs::exists(ex)) r.extraction = ReadJsonFile(ex.string());
  return r;
}

}  // namespace

std::vector<std::string> SplitTasks(const std::string& list) {
  std::vector<std::string> tasks;
  std::stringstream ss(list);
  for (std::string item; std::getline(ss, item, ';');) {
    const std::string t = Trim(item);
    if (t.empty()) throw Error("the task list '" + list + "' has an empty item; separate tasks with ';'");
    tasks.push_back(t);
  }
  if (tasks.empty()) throw Error("the task list is empty; give tasks separated by ';'");
  return tasks;
}

std::string TaskSlug(const std::string& task) {
  std::string slug;
  std::stringstream ss(task);
  for (std::string w; ss >> w;) {
    std::string lower;
    for (char c : w) {
      if (std::isalnum(static_cast<unsigned char>(c))) lower += char(std::tolower(static_cast<unsigned char>(c)));
    }
    if (lower.empty() || lower == "the" || lower == "object" || lower == "objects" || lower == "a") continue;
    slug += (slug.empty() ? "" : "_") + lower;
  }
  return slug.empty() ? "task" : slug;
}

nlohmann::json CurriculumTaskResult::ToJson() const {
  auto opt = [](int64_t v) { return v < 0 ? nlohmann::json(nullptr) : nlohmann::json(v); };
  return {{"task", task}, {"dir", dir}, {"env_steps", env_steps}, {"steps_to_50", opt(steps_to_50)},
          {"steps_to_90", opt(steps_to_90)}, {"success_before_first_env_step", success_before},
          {"final_success", final_success}, {"extraction", extraction}};
}

std::vector<CurriculumTaskResult> RunCurriculum(const CurriculumSpec& spec, const CurriculumProgress& progress,
                                                CollectorFactory factory) {
  if (spec.tasks.empty()) throw Error("a curriculum needs at least one task (--tasks \"T1;T2\")");
  if (spec.store.empty()) throw Error("a curriculum needs a lifelong store (--store STORE)");
  for (const std::string& t : spec.tasks) ParseTask(t);  // refuse a bad task before any run starts
  const fs::path out(spec.out);
  const fs::path spec_path = out / "curriculum.json";
  const nlohmann::json want = SpecJson(spec);
  if (fs::exists(spec_path)) {
    const nlohmann::json have = ReadJsonFile(spec_path.string());
    if (have != want) {
      throw Error(spec.out + " holds another curriculum (its curriculum.json differs in " +
                  std::string(have.value("tasks", nlohmann::json()) != want["tasks"] ? "the tasks"
                              : have.value("store", nlohmann::json()) != want["store"] ? "the store"
                              : have.value("reuse", nlohmann::json()) != want["reuse"] ? "reuse"
                                                                                       : "the run settings") +
                  "); choose another --out, or repeat the command it was started with");
    }
  } else {
    if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out))) {
      throw Error(spec.out + " exists and is not a curriculum directory; choose another --out");
    }
    fs::create_directories(out);
    WriteTextFile(spec_path.string(), want.dump(2) + "\n");
  }
  std::vector<CurriculumTaskResult> results;
  for (std::size_t i = 0; i < spec.tasks.size(); ++i) {
    const std::string prefix = (i < 10 ? "0" : "") + std::to_string(i) + "_";
    const std::string dir = (out / (prefix + TaskSlug(spec.tasks[i]))).string();
    std::unique_ptr<CollectInferRun> run;
    if (fs::exists(fs::path(dir) / run_file::kConfig)) {
      run = CollectInferRun::Resume(dir, 0, factory);
    } else {
      AgentConfig c = spec.base;
      c.task = spec.tasks[i];
      c.store = spec.store;
      c.reuse = spec.reuse;
      run = CollectInferRun::Create(c, dir, factory);
    }
    while (!run->Finished()) {
      const RoundMetrics m = run->Step();
      if (progress) progress(int(i), spec.tasks[i], m);
    }
    results.push_back(Summarize(spec.tasks[i], dir, *run));
  }
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : results) rows.push_back(r.ToJson());
  WriteTextFile((out / "summary.json").string(), nlohmann::json{{"reuse", spec.reuse}, {"tasks", rows}}.dump(2) + "\n");
  return results;
}

}  // namespace lcagent::agent
