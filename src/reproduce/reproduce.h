// `lcagent reproduce`: the paper's experiments (reproduce/stages.h) run into one report directory,
// resumable, with the binary that runs them pinned in it, then the report written. Layout:
//   REPORT/bin/lcagent, bin/assets/, bin/REVISION  the binary every job runs (copied at the first call,
//                                                  so a later call, from any build, continues the same)
//   REPORT/reproduce.toml   this call's settings (scale, seeds, stages, parallel jobs, revision)
//   REPORT/machine.json     cores, memory, libtorch, MuJoCo and Mesa versions
//   REPORT/reproduction.json the stages and their jobs (what the report reads)
//   REPORT/<stage>/...      the jobs' outputs (reproduce/job_runner.h)
//   REPORT/report.md, report.html
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reproduce/job_runner.h"
#include "reproduce/stages.h"

namespace lcagent::reproduce {

struct ReproduceOptions {
  std::string out;
  PlanOptions plan;
  std::vector<std::string> only;  // stage names; empty: all
  int parallel = 2;
  std::vector<AdoptSource> adopt;
  bool adopt_any_revision = false;
  bool progress = true;
  bool write_report = true;
  std::string binary;    // this binary (copied into REPORT/bin at the first call)
  std::string assets;    // its asset directory
  std::string revision;  // its revision
  nlohmann::json machine = nlohmann::json::object();
};

struct ReproduceResult {
  std::vector<Job> jobs;
  std::vector<JobOutcome> outcomes;
  std::string pinned_revision;  // of REPORT/bin/lcagent
  std::string report_html;      // "" when not written
  double wall_s = 0;
};

ReproduceResult Reproduce(const ReproduceOptions& options);

// The TOML of a call's settings (REPORT/reproduce.toml).
std::string SettingsToml(const ReproduceOptions& options, const std::string& pinned_revision);

}  // namespace lcagent::reproduce
