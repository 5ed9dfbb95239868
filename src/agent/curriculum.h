// Learning tasks in sequence over one lifelong store (paper, section 5.2, Figure 6): each task is
// a fresh Collect & Infer run (the policy re-initialised, as the paper does), appending its
// episodes to the store; with reuse, each run first extracts from what the earlier tasks stored.
//
// Directory RUN/:
//   curriculum.json      the tasks, store, reuse and the base config (a re-run must match it)
//   NN_<task slug>/      the run of task NN (collect_infer.h's run directory)
//   summary.json         one row per task once all are done
// Re-running the same command continues: a finished task is kept, an unfinished one resumed.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "agent/agent_config.h"
#include "agent/collect_infer.h"

namespace lcagent::agent {

// What to learn, in order, and how.
struct CurriculumSpec {
  std::vector<std::string> tasks;  // instructions, in order
  std::string store;               // the lifelong store (required)
  bool reuse = true;               // extract from the store at the start of each task
  AgentConfig base;                // every run's settings but task, store and reuse
  std::string out;                 // RUN/
};

// Splits "T1;T2;T3" into trimmed, non-empty tasks; throws lcagent::Error on an empty list or item.
std::vector<std::string> SplitTasks(const std::string& list);

// "Stack the red object on the blue object" -> "stack_red_on_blue" (directory names).
std::string TaskSlug(const std::string& task);

// One task's outcome.
struct CurriculumTaskResult {
  std::string task, dir;
  int64_t env_steps = 0;          // training env steps spent on the task
  int64_t steps_to_50 = -1, steps_to_90 = -1;  // env steps at which greedy success first reached it (-1: not)
  double success_before = 0;      // greedy success at round 0: before its first new env step
  double final_success = 0;
  nlohmann::json extraction;      // the run's extraction.json (null without reuse or for the first task)
  nlohmann::json ToJson() const;
};

// Called after every round of every task: the task's index and the round.
using CurriculumProgress = std::function<void(int task, const std::string& text, const RoundMetrics& m)>;

// Runs (or continues) the curriculum; returns one result per task and writes RUN/summary.json.
// Throws lcagent::Error when RUN/ holds a different curriculum (naming what differs).
std::vector<CurriculumTaskResult> RunCurriculum(const CurriculumSpec& spec, const CurriculumProgress& progress,
                                                CollectorFactory factory = nullptr);

}  // namespace lcagent::agent
