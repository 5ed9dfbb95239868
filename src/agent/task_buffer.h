// The task buffer: behavioural-cloning samples from rewarded episode prefixes (paper: the
// experience buffer, or "new task buffer" of section 5.2).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <torch/types.h>

#include "agent/episode.h"

namespace lcagent::agent {

// A minibatch for BcTrainer::Step.
struct BcBatch {
  torch::Tensor goals;   // float [B, goal_dim]
  torch::Tensor states;  // float [B, kStateSize]
  torch::Tensor cells;   // int64 [B]
};

// (goal, state, action-cell) samples; goals are rows of a small table (one per task or sub-goal).
class TaskBuffer {
 public:
  explicit TaskBuffer(int goal_dim);

  // Adds a goal embedding row (or finds an identical one) and returns its id.
  int AddGoal(const std::vector<float>& embedding);
  // Appends the first `length` samples (s_t, a_t), t < length, of an episode, conditioned on `goal`,
  // sample t drawn with weight decay^(length - 1 - t): 1 for the action that earned the reward, less
  // for the exploration before it (decay 1: the paper's plain prefix).
  // `source` names what rewarded the prefix (the agent: 0 the env reward, 1 + g sub-goal g).
  void AddPrefix(const Episode& episode, int length, int goal, double decay = 1.0, int source = 0);

  // Samples held.
  int64_t size() const { return static_cast<int64_t>(cells_.size()); }
  // Prefixes added.
  int64_t prefixes() const { return prefixes_; }
  // Goal embedding size.
  int goal_dim() const { return goal_dim_; }
  // Goals in the table.
  int goals() const { return static_cast<int>(goal_table_.size()); }

  // `batch` samples drawn with replacement, each with probability proportional to its weight;
  // throws lcagent::Error when empty. With `balance_sources`, each draw first picks one of the
  // sources present uniformly, then a sample of that source by weight, so a reward that comes often
  // (a sub-goal) cannot crowd out a rarer one (the task's own reward) in the minibatches. With
  // `source0_share` in (0, 1) as well, source 0 (the agent's env reward), when present with others,
  // is picked with that probability and the other sources share the rest equally.
  BcBatch Sample(int batch, std::mt19937_64& rng, bool balance_sources = false, double source0_share = 0) const;
  // Every sample in the order added (goal embedding, state, cell), and their BC weights: for tools
  // that study the buffer itself (agent/bc_probe.h).
  BcBatch All() const;
  const std::vector<float>& weights() const { return weights_; }
  // Distinct reward sources present.
  int sources() const { return static_cast<int>(by_source_.size()); }

  // Saves to one safetensors file; Load checks every tensor and throws lcagent::Error naming the
  // file and the problem (truncated file, wrong shapes, an out-of-range goal or cell id).
  void Save(const std::string& path) const;
  static TaskBuffer Load(const std::string& path);

 private:
  int goal_dim_;
  int64_t prefixes_ = 0;
  std::vector<std::vector<float>> goal_table_;
  std::vector<std::array<float, kStateSize>> states_;
  std::vector<int32_t> cells_;
  std::vector<int32_t> goal_ids_;
  std::vector<float> weights_;
  std::vector<int32_t> sources_;
  std::vector<double> cumulative_;  // running sums of weights_, for sampling
  struct Source {
    std::vector<int64_t> samples;     // indices into the sample arrays
    std::vector<double> cumulative;   // running sums of their weights
  };
  std::map<int32_t, Source> by_source_;
  void Index(int64_t sample);  // appends sample to cumulative_ and by_source_
  BcBatch Gather(const std::vector<int64_t>& rows) const;  // the samples at `rows`, in that order
};

}  // namespace lcagent::agent
