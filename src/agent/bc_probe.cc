#include "agent/bc_probe.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include "agent/task_buffer.h"
#include "core/error.h"
#include "core/rng.h"
#include "policy/action_grid.h"
#include "policy/bc_trainer.h"
#include "policy/policy_net.h"

namespace lcagent::agent {
namespace {

bool NothingHeld(const float* s) { return s[12] + s[13] + s[14] < 0.5f; }

// Share of `rows` (nothing held) whose greedy cell lies within `radius` of the object.
double OnObject(policy::PolicyNetImpl& net, const BcBatch& all, const std::vector<int64_t>& rows, int obj, double radius) {
  if (rows.empty()) return 0;
  const torch::Tensor idx = torch::tensor(rows, torch::kInt64);
  torch::NoGradGuard no_grad;
  const bool was_training = net.is_training();
  net.eval();
  const torch::Tensor states = all.states.index_select(0, idx);
  const torch::Tensor best = net.forward(all.goals.index_select(0, idx), states).argmax(1);
  net.train(was_training);
  const torch::Tensor xy = net.cell_centres.index_select(0, best);
  const torch::Tensor d = (xy - states.narrow(1, 3 * obj, 2)).pow(2).sum(1).sqrt();
  return (d < radius).to(torch::kFloat64).mean().item<double>();
}

}  // namespace

BcProbeResult RunBcProbe(const std::string& buffer_path, const BcProbeConfig& c,
                         const std::function<void(int, const BcProbeResult&)>& progress) {
  if (std::find(std::begin(kBcProbeLabels), std::end(kBcProbeLabels), c.labels) == std::end(kBcProbeLabels)) {
    throw Error("bc probe: labels must be buffer, centre or spread, got \"" + c.labels + "\"");
  }
  if (c.steps < 1) throw Error("bc probe: steps must be at least 1");
  if (!(c.square > 0) || !(c.grasp_radius > 0)) throw Error("bc probe: square and grasp_radius must be positive");
  c.policy.Validate();
  const TaskBuffer buffer = TaskBuffer::Load(buffer_path);
  if (buffer.size() == 0) throw Error("bc probe: '" + buffer_path + "' holds no samples");
  if (buffer.goal_dim() != c.policy.goal_dim) {
    throw Error("bc probe: '" + buffer_path + "' has goals of size " + std::to_string(buffer.goal_dim()) +
                ", the policy takes " + std::to_string(c.policy.goal_dim));
  }
  BcBatch all = buffer.All();
  const policy::ActionGrid grid{c.policy.grid, c.policy.workspace_half};
  const int obj = ColorIndex(c.object);
  const int64_t n = buffer.size();
  std::mt19937_64 rng(DeriveSeed(c.seed, 1));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  torch::Tensor labels = all.cells.clone();
  const float* s = all.states.data_ptr<float>();
  int64_t* lab = labels.data_ptr<int64_t>();
  std::vector<int64_t> train, test_free, train_free;
  std::vector<double> train_weights;
  double on_w = 0, free_w = 0;
  for (int64_t i = 0; i < n; ++i) {
    const float* si = s + i * kStateSize;
    const bool free = NothingHeld(si);
    if (free && c.labels != "buffer") {
      double dx = 0, dy = 0;
      if (c.labels == "spread") {
        do {
          dx = unit(rng) * c.grasp_radius;
          dy = unit(rng) * c.grasp_radius;
        } while (dx * dx + dy * dy > c.grasp_radius * c.grasp_radius);
      }
      lab[i] = grid.CellOf(si[3 * obj] + dx, si[3 * obj + 1] + dy);
    }
    const double sq = std::floor(si[3 * obj] / c.square) + std::floor(si[3 * obj + 1] / c.square);
    const bool in_train = std::fmod(std::fabs(sq), 2.0) < 0.5;
    if (in_train) {
      const double w = buffer.weights()[i];
      train.push_back(i);
      train_weights.push_back(w);
      if (free) {
        train_free.push_back(i);
        const auto centre = grid.CenterOf(static_cast<int>(lab[i]));
        free_w += w;
        if (std::hypot(centre[0] - si[3 * obj], centre[1] - si[3 * obj + 1]) < c.grasp_radius) on_w += w;
      }
    } else if (free) {
      test_free.push_back(i);
    }
  }
  if (train_free.empty() || test_free.empty()) {
    throw Error("bc probe: the checkerboard split of '" + buffer_path + "' leaves no nothing-held states in the " +
                (train_free.empty() ? "training" : "test") + " half (a smaller --square may help)");
  }
  BcProbeResult r;
  r.samples = n;
  r.train_samples = static_cast<int64_t>(train.size());
  r.test_samples = static_cast<int64_t>(test_free.size());
  r.label_on_object = free_w > 0 ? on_w / free_w : 0;
  policy::BcTrainer trainer(policy::MakePolicyNet(c.policy, DeriveSeed(c.seed, 2)), c.bc);
  std::discrete_distribution<int64_t> draw(train_weights.begin(), train_weights.end());
  const int quarter = std::max(1, c.steps / 4);
  for (int step = 1; step <= c.steps; ++step) {
    std::vector<int64_t> rows(static_cast<std::size_t>(c.bc.batch_size));
    for (int64_t& k : rows) k = train[static_cast<std::size_t>(draw(rng))];
    const torch::Tensor idx = torch::tensor(rows, torch::kInt64);
    torch::Tensor states = all.states.index_select(0, idx), cells = labels.index_select(0, idx);
    policy::AugmentBatch(states, cells, grid, c.augment, rng);
    r.loss = trainer.Step(all.goals.index_select(0, idx), states, cells);
    if (step % quarter == 0 || step == c.steps) {
      r.train_on_object = OnObject(*trainer.net(), all, train_free, obj, c.grasp_radius);
      r.test_on_object = OnObject(*trainer.net(), all, test_free, obj, c.grasp_radius);
      if (progress) progress(step, r);
    }
  }
  return r;
}

}  // namespace lcagent::agent
