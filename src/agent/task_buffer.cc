#include "agent/task_buffer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "core/error.h"
#include "nn/tensor_file.h"

namespace lcagent::agent {

TaskBuffer::TaskBuffer(int goal_dim) : goal_dim_(goal_dim) {
  if (goal_dim <= 0) throw Error("TaskBuffer: goal_dim must be positive, got " + std::to_string(goal_dim));
}

int TaskBuffer::AddGoal(const std::vector<float>& embedding) {
  if (static_cast<int>(embedding.size()) != goal_dim_) {
    throw Error("TaskBuffer: a goal embedding of " + std::to_string(embedding.size()) + " floats, the buffer holds " +
                std::to_string(goal_dim_) + "-d goals");
  }
  for (size_t i = 0; i < goal_table_.size(); ++i) {
    if (goal_table_[i] == embedding) return static_cast<int>(i);
  }
  goal_table_.push_back(embedding);
  return static_cast<int>(goal_table_.size()) - 1;
}

void TaskBuffer::Index(int64_t i) {
  const double w = weights_[i];
  cumulative_.push_back((cumulative_.empty() ? 0.0 : cumulative_.back()) + w);
  Source& src = by_source_[sources_[i]];
  src.samples.push_back(i);
  src.cumulative.push_back((src.cumulative.empty() ? 0.0 : src.cumulative.back()) + w);
}

void TaskBuffer::AddPrefix(const Episode& episode, int length, int goal, double decay, int source) {
  if (goal < 0 || goal >= goals()) throw Error("TaskBuffer: unknown goal id " + std::to_string(goal));
  if (!(decay > 0.0 && decay <= 1.0)) throw Error("TaskBuffer: prefix decay must lie in (0, 1], got " + std::to_string(decay));
  if (length < 0 || length > episode.actions()) {
    throw Error("TaskBuffer: prefix of " + std::to_string(length) + " samples from an episode of " +
                std::to_string(episode.actions()) + " actions");
  }
  for (int t = 0; t < length; ++t) {
    states_.push_back(episode.states[t]);
    cells_.push_back(episode.cells[t]);
    goal_ids_.push_back(goal);
    weights_.push_back(static_cast<float>(std::pow(decay, length - 1 - t)));
    sources_.push_back(source);
    Index(size() - 1);
  }
  ++prefixes_;
}

BcBatch TaskBuffer::Sample(int batch, std::mt19937_64& rng, bool balance_sources, double source0_share) const {
  if (cells_.empty()) throw Error("TaskBuffer: cannot sample from an empty buffer");
  if (!(source0_share >= 0.0 && source0_share < 1.0)) {
    throw Error("TaskBuffer: the share of source 0 must lie in [0, 1), got " + std::to_string(source0_share));
  }
  std::vector<const Source*> sources;
  for (const auto& [id, src] : by_source_) sources.push_back(&src);
  std::uniform_int_distribution<size_t> pick_source(0, sources.size() - 1);
  std::uniform_int_distribution<size_t> pick_other(1, sources.size() - 1);
  const bool share0 = source0_share > 0.0 && sources.size() > 1 && by_source_.begin()->first == 0;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // The sample whose weight interval holds u * total, in running sums `cum`.
  auto draw = [&](const std::vector<double>& cum) {
    const double x = u(rng) * cum.back();
    return std::min<int64_t>(static_cast<int64_t>(cum.size()) - 1,
                             std::upper_bound(cum.begin(), cum.end(), x) - cum.begin());
  };
  std::vector<int64_t> rows(static_cast<std::size_t>(batch));
  for (int64_t& k : rows) {
    if (balance_sources) {
      const Source& src = *sources[!share0 ? pick_source(rng) : u(rng) < source0_share ? 0 : pick_other(rng)];
      k = src.samples[draw(src.cumulative)];
    } else {
      k = draw(cumulative_);
    }
  }
  return Gather(rows);
}

BcBatch TaskBuffer::All() const {
  std::vector<int64_t> rows(static_cast<std::size_t>(size()));
  for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = static_cast<int64_t>(k);
  return Gather(rows);
}

BcBatch TaskBuffer::Gather(const std::vector<int64_t>& rows) const {
  const int64_t n = static_cast<int64_t>(rows.size());
  BcBatch b;
  b.goals = torch::empty({n, goal_dim_});
  b.states = torch::empty({n, kStateSize});
  b.cells = torch::empty({n}, torch::kInt64);
  float* g = b.goals.data_ptr<float>();
  float* s = b.states.data_ptr<float>();
  int64_t* c = b.cells.data_ptr<int64_t>();
  for (int64_t i = 0; i < n; ++i) {
    const int64_t k = rows[static_cast<std::size_t>(i)];
    std::memcpy(g + i * goal_dim_, goal_table_[goal_ids_[k]].data(), goal_dim_ * sizeof(float));
    std::memcpy(s + i * kStateSize, states_[k].data(), kStateSize * sizeof(float));
    c[i] = cells_[k];
  }
  return b;
}

void TaskBuffer::Save(const std::string& path) const {
  const int64_t n = size();
  const int64_t goal_rows = static_cast<int64_t>(goal_table_.size());
  torch::Tensor table = torch::zeros({goal_rows, static_cast<int64_t>(goal_dim_)});
  for (int64_t i = 0; i < goal_rows; ++i) {
    std::memcpy(table.data_ptr<float>() + i * goal_dim_, goal_table_[i].data(), goal_dim_ * sizeof(float));
  }
  torch::Tensor states = torch::empty({n, kStateSize});
  if (n) std::memcpy(states.data_ptr<float>(), states_.data(), n * kStateSize * sizeof(float));
  torch::Tensor cells = torch::empty({n}, torch::kInt32);
  torch::Tensor ids = torch::empty({n}, torch::kInt32);
  torch::Tensor weights = torch::empty({n}, torch::kFloat32);
  torch::Tensor sources = torch::empty({n}, torch::kInt32);
  if (n) {
    std::memcpy(sources.data_ptr<int32_t>(), sources_.data(), n * sizeof(int32_t));
    std::memcpy(cells.data_ptr<int32_t>(), cells_.data(), n * sizeof(int32_t));
    std::memcpy(ids.data_ptr<int32_t>(), goal_ids_.data(), n * sizeof(int32_t));
    std::memcpy(weights.data_ptr<float>(), weights_.data(), n * sizeof(float));
  }
  SaveTensorFile(path,
                 {{"goal_table", table}, {"states", states}, {"cells", cells}, {"goal_ids", ids}, {"weights", weights},
                  {"sources", sources}},
                 {{"format", "lcagent-task-buffer"}, {"prefixes", std::to_string(prefixes_)}});
}

TaskBuffer TaskBuffer::Load(const std::string& path) {
  std::map<std::string, std::string> meta;
  const TensorMap t = LoadTensorFile(path, &meta);
  auto need = [&](const std::string& name, torch::ScalarType type, int64_t dim) -> const torch::Tensor& {
    auto it = t.find(name);
    if (it == t.end()) throw Error(path + ": not a task buffer (tensor '" + name + "' missing)");
    if (it->second.scalar_type() != type || it->second.dim() != dim) {
      throw Error(path + ": tensor '" + name + "' has the wrong dtype or rank");
    }
    return it->second;
  };
  const torch::Tensor& goals = need("goal_table", torch::kFloat32, 2);
  const torch::Tensor& states = need("states", torch::kFloat32, 2);
  const torch::Tensor& cells = need("cells", torch::kInt32, 1);
  const torch::Tensor& ids = need("goal_ids", torch::kInt32, 1);
  const torch::Tensor& weights = need("weights", torch::kFloat32, 1);
  const torch::Tensor& sources = need("sources", torch::kInt32, 1);
  const int64_t n = cells.size(0);
  if (states.size(0) != n || states.size(1) != kStateSize || ids.size(0) != n || weights.size(0) != n || sources.size(0) != n ||
      goals.size(1) <= 0) {
    throw Error(path + ": task buffer tensors disagree in length (states " + std::to_string(states.size(0)) +
                ", cells " + std::to_string(n) + ", goal ids " + std::to_string(ids.size(0)) + ", weights " +
                std::to_string(weights.size(0)) + ", sources " + std::to_string(sources.size(0)) + ")");
  }
  TaskBuffer b(static_cast<int>(goals.size(1)));
  for (int64_t i = 0; i < goals.size(0); ++i) {
    const float* row = goals.data_ptr<float>() + i * b.goal_dim_;
    b.goal_table_.emplace_back(row, row + b.goal_dim_);
  }
  b.states_.resize(n);
  if (n) std::memcpy(b.states_.data(), states.data_ptr<float>(), n * kStateSize * sizeof(float));
  b.cells_.assign(cells.data_ptr<int32_t>(), cells.data_ptr<int32_t>() + n);
  b.goal_ids_.assign(ids.data_ptr<int32_t>(), ids.data_ptr<int32_t>() + n);
  b.weights_.assign(weights.data_ptr<float>(), weights.data_ptr<float>() + n);
  b.sources_.assign(sources.data_ptr<int32_t>(), sources.data_ptr<int32_t>() + n);
  for (int64_t i = 0; i < n; ++i) {
    if (b.goal_ids_[i] < 0 || b.goal_ids_[i] >= b.goals() || b.cells_[i] < 0) {
      throw Error(path + ": sample " + std::to_string(i) + " has an invalid goal id or cell");
    }
    if (!(b.weights_[i] > 0.0f && b.weights_[i] <= 1.0f)) {
      throw Error(path + ": sample " + std::to_string(i) + " has an invalid weight " + std::to_string(b.weights_[i]));
    }
    b.Index(i);
  }
  auto it = meta.find("prefixes");
  b.prefixes_ = it == meta.end() ? 0 : std::stoll(it->second);
  return b;
}

}  // namespace lcagent::agent
