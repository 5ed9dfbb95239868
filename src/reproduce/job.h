// One experiment of the reproduction: a run of an lcagent subcommand, where its output goes, how
// it continues after an interruption, and what it costs. Jobs are plain data, made by the stage
// table (reproduce/stages.h) and carried out by the runner (reproduce/job_runner.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lcagent::reproduce {

struct Job {
  // Its path under the report directory, without extension, e.g.
  // "explore/pointer/stack_red_on_blue/vlm_seed0": the command fills the directory REPORT/<id>
  // (created empty before it starts) and its --json output becomes REPORT/<id>.json, the mark
  // that the job is done; its stderr goes to REPORT/<id>.log.
  std::string id;
  std::string stage;
  // The subcommand and its flags; "{dir}" stands for the absolute path of REPORT/<id>, "{report}"
  // for the report directory's, "{assets}" for the asset directory of the binary that runs it.
  std::vector<std::string> args;
  // How a job cut short continues: when REPORT/<id>/<resume_marker> exists (the directory is not
  // empty, for "."), these flags run instead of `args`; when empty, the job starts again.
  std::vector<std::string> resume_args;
  std::string resume_marker;
  // Jobs (ids) whose results this one reads; it starts only after they are done.
  std::vector<std::string> after;
  // Expected seconds on a 2-core machine, two jobs at a time (for the ETA before any ran): what the
  // same job took in the full reproduction of 2026-12-21 where it ran there, else earlier runs.
  double cost_s = 10;
  // The env-step budget when the command writes REPORT/<id>/metrics.csv (progress inside a run).
  int64_t steps = 0;
  // A non-zero exit is a finding, not a failure (an imitation that refuses an impossible
  // sequence, an expert that fails its demonstration): REPORT/<id>.json gets {"error": ...}.
  bool failure_is_result = false;
  // Fields (dotted paths) a finished run's config.json must hold to be adopted in place of this
  // job, e.g. {"task": "...", "policy.head": "grid"}; empty: such runs are never adopted.
  nlohmann::json expect = nlohmann::json::object();
};

}  // namespace lcagent::reproduce
