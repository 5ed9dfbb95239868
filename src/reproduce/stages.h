// The paper's experiments as stages of `lcagent reproduce`: one row per stage, in the order they
// run, each turning a scale (quick or full) and a number of seeds into the jobs that measure it.
// Adding an experiment is a row here and a section in the report (scripts/report.py).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "reproduce/job.h"

namespace lcagent::reproduce {

enum class Scale {
  kQuick,  // minutes on a laptop: the pointer head's exploration, the shipped skills and VLM
  kFull,   // the paper's scale: every head, every seed, the VLM study, the imitation VLM trained
};
const char* ScaleName(Scale scale);

struct PlanOptions {
  Scale scale = Scale::kQuick;
  int seeds = 0;  // seeds of the learning runs; 0: the scale's default (quick 1, full 3)
};
// The seeds a plan uses: `seeds` when positive, else the scale's default.
int SeedCount(const PlanOptions& options);

struct StageSpec {
  const char* name;   // what --only takes: "explore-pointer"
  const char* claim;  // the paper's claim it measures, with its section
  // Its jobs at a scale (none: the stage is not part of that scale).
  std::function<std::vector<Job>(const PlanOptions&)> jobs;
};

// Every stage, in the order they run.
const std::vector<StageSpec>& AllStages();

// The stage names of a comma-separated --only list, checked: an unknown name throws
// lcagent::Error naming it, the closest stage name and the list of them. "" gives every stage.
std::vector<std::string> ParseStageList(const std::string& csv);

// The jobs of the chosen stages (all when `only` is empty), in the table's order.
std::vector<Job> PlanJobs(const PlanOptions& options, const std::vector<std::string>& only = {});

// The commands the skills and imitation stages carry out: never trained as tasks by the skills.
const std::vector<std::string>& NewCommands();

}  // namespace lcagent::reproduce
