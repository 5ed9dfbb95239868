// One round of a run as metrics.csv records it, for task runs and skill runs alike. The columns
// are declared once, by VisitMetricsColumns; the header, the rows and reading a row back (by the
// header's names, not by position) all come from it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "agent/collector.h"

namespace lcagent::agent {

// One metrics.csv row.
struct RoundMetrics {
  int round = 0;
  int64_t env_steps = 0;             // training env steps so far (the x-axis)
  int64_t episodes = 0;              // training episodes so far
  int64_t buffer_samples = 0;
  int64_t buffer_prefixes = 0;
  int64_t env_rewards = 0;           // training episodes the env rewarded (a skill run: their own skill succeeded), so far
  int64_t subgoal_rewards = 0;       // sub-goal rewards given (first detections), so far
  int64_t subgoal_rewards_true = 0;  // ... of which the annotator agrees at that observation
  int64_t subgoal_missed = 0;        // sub-goal first occurrences (annotator) that earned no reward
  double reward_precision = 0;       // subgoal_rewards_true / subgoal_rewards (NaN when none)
  std::vector<double> success;       // greedy success per goal on the evaluation seeds, in goal order
  double eval_success = 0;           // their mean (a task run: its one goal's)
  double min_success = 0;            // their minimum
  double bc_loss = 0;                // mean BC loss of the round (NaN when no BC ran)
  double collect_s = 0, infer_s = 0, bc_s = 0, eval_s = 0;  // this round's phases
  double wall_s = 0;                 // run time so far (all rounds, across resumes)
  double store_s = 0;                // this round's appends to the lifelong store (inside infer_s)
  double checkpoint_s = 0;           // the checkpoint written after the previous row (inside this row's
                                     // wall_s); 0 for round 0, NaN for the first round after a resume
  double busy_s = 0;                 // this round's loop time: collect + infer + bc (async: collect||bc + infer); not in the CSV
  double steps_per_s = 0;            // this round's env steps / busy_s; not in the CSV
  CollectStats collect;              // where the collect time went (its seconds are in the CSV)
};

// Which columns a run's metrics.csv has: a task run's (one goal: eval_success, subgoal_missed) or,
// with `goal_slugs`, a skill run's (mean_success, min_success, success_<slug> per goal).
struct MetricsColumns {
  std::vector<std::string> goal_slugs;  // empty: a task run
};

// Calls v(name, field, added) for every column in order; `field` is an int, int64_t or double
// member of `m` (a const or mutable RoundMetrics); `added` is true for the columns that came after
// the first runs were written (a file without them still reads: NaN there). Resize m.success to
// the goals first.
template <class M, class V>
void VisitMetricsColumns(M& m, const MetricsColumns& columns, V&& visit) {
  const bool per_goal = !columns.goal_slugs.empty();
  auto v = [&](const std::string& name, auto& field) { visit(name, field, false); };
  auto added = [&](const std::string& name, auto& field) { visit(name, field, true); };
  v("round", m.round);
  v("env_steps", m.env_steps);
  v("episodes", m.episodes);
  v("buffer_samples", m.buffer_samples);
  v("buffer_prefixes", m.buffer_prefixes);
  v("env_rewards", m.env_rewards);
  v("subgoal_rewards", m.subgoal_rewards);
  v("subgoal_rewards_true", m.subgoal_rewards_true);
  if (!per_goal) v("subgoal_missed", m.subgoal_missed);
  v("reward_precision", m.reward_precision);
  if (per_goal) {
    v("mean_success", m.eval_success);
    v("min_success", m.min_success);
    for (size_t g = 0; g < columns.goal_slugs.size(); ++g) v("success_" + columns.goal_slugs[g], m.success[g]);
  } else {
    v("eval_success", m.eval_success);
  }
  v("bc_loss", m.bc_loss);
  v("collect_s", m.collect_s);
  v("infer_s", m.infer_s);
  v("bc_s", m.bc_s);
  v("eval_s", m.eval_s);
  v("wall_s", m.wall_s);
  // Where this round's collect time went, in actor-seconds (summed over the actors: physics,
  // rendering, the VLM's embedding, the policy), the store appends inside infer_s, and the
  // checkpoint before this row.
  added("collect_env_s", m.collect.env_s);
  added("collect_render_s", m.collect.render_s);
  added("collect_embed_s", m.collect.embed_s);
  added("collect_policy_s", m.collect.policy_s);
  added("store_s", m.store_s);
  added("checkpoint_s", m.checkpoint_s);
}

// True when `header` has every column of `columns` but the added ones (VisitMetricsColumns): such
// a file is read with NaN in the columns it lacks and, on resume, rewritten under the whole header.
bool MetricsHeaderReadable(const std::string& header, const MetricsColumns& columns);

// metrics.csv's header line (no newline) and a row in its format.
std::string MetricsCsvHeader(const MetricsColumns& columns = {});
std::string MetricsCsvRow(const RoundMetrics& m, const MetricsColumns& columns = {});
// A row read back under `header` (the file's first line): every column of `columns` by its name
// (NaN for a column that may be absent and is). A task run's row gets success = {eval_success}.
// Throws lcagent::Error naming `source` when another column is missing or a cell is not a number.
RoundMetrics ParseMetricsRow(const std::string& header, const std::string& line, const MetricsColumns& columns,
                             const std::string& source);

}  // namespace lcagent::agent
