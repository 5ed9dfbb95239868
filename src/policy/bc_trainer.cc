#include "policy/bc_trainer.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "core/error.h"
#include "core/parallel.h"
#include "nn/state_dict_loader.h"
#include "nn/tensor_file.h"

namespace lcagent::policy {
namespace {

constexpr const char* kPolicyFormat = "lcagent-policy";
constexpr const char* kTrainerFormat = "lcagent-bc";
constexpr const char* kFormatVersion = "1";
const std::string kAdamPrefix = "adam/";

std::string Shape(const torch::Tensor& t) {
  std::string s = "[";
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + "]";
}

std::string AdamKey(const torch::Tensor& p) { return c10::guts::to_string(p.unsafeGetTensorImpl()); }

std::map<std::string, std::string> Metadata(const PolicyNetImpl& net, const char* format, int64_t steps) {
  return {{"format", format},
          {"format_version", kFormatVersion},
          {"config", PolicyConfigToJson(net.config).dump()},
          {"steps", std::to_string(steps)}};
}

// What a checkpoint file holds, split into weights and Adam tensors, with its metadata checked.
struct Checkpoint {
  PolicyConfig config;
  std::string format;
  int64_t steps = 0;
  TensorMap weights, adam;
};

Checkpoint ReadCheckpoint(const std::string& path) {
  std::map<std::string, std::string> meta;
  TensorMap all = LoadTensorFile(path, &meta);
  const std::string pre = "policy checkpoint '" + path + "': ";
  Checkpoint ck;
  auto it = meta.find("format");
  if (it == meta.end() || (it->second != kPolicyFormat && it->second != kTrainerFormat)) {
    throw Error(pre + "metadata \"format\" is " + (it == meta.end() ? "missing" : "\"" + it->second + "\"") +
                ", expected \"" + kPolicyFormat + "\" or \"" + kTrainerFormat + "\"; not a policy file");
  }
  ck.format = it->second;
  it = meta.find("format_version");
  if (it == meta.end() || it->second != kFormatVersion) {
    throw Error(pre + "unsupported format_version " + (it == meta.end() ? "(missing)" : it->second) +
                ", this build reads " + kFormatVersion);
  }
  it = meta.find("config");
  if (it == meta.end()) throw Error(pre + "metadata lacks \"config\"");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(it->second);
  } catch (const nlohmann::json::exception& e) {
    throw Error(pre + "metadata \"config\" is not JSON: " + e.what());
  }
  ck.config = PolicyConfigFromJson(j, path);
  it = meta.find("steps");
  if (it != meta.end()) {
    try {
      std::size_t used = 0;
      ck.steps = std::stoll(it->second, &used);
      if (used != it->second.size() || ck.steps < 0) throw std::invalid_argument("steps");
    } catch (const std::exception&) {
      throw Error(pre + "metadata \"steps\" is not a non-negative integer: \"" + it->second + "\"");
    }
  }
  for (auto& [name, t] : all) {
    if (name.compare(0, kAdamPrefix.size(), kAdamPrefix) == 0) {
      ck.adam.emplace(name, std::move(t));
    } else {
      ck.weights.emplace(name, std::move(t));
    }
  }
  return ck;
}

void CheckSameConfig(const PolicyConfig& file, const PolicyConfig& model, const std::string& path) {
  if (file.head != model.head) {
    throw Error("policy checkpoint '" + path + "': made with the " + file.head + " head, but the model has the " +
                model.head + " head (--policy-head " + file.head + " loads it; a head cannot be swapped in a checkpoint)");
  }
  const nlohmann::json a = PolicyConfigToJson(file), b = PolicyConfigToJson(model);
  if (a != b) {
    throw Error("policy checkpoint '" + path + "': written for config " + a.dump() + " but the model has " + b.dump());
  }
}

}  // namespace

BcTrainer::BcTrainer(PolicyNet net, BcConfig config)
    : net_(std::move(net)),
      config_(config),
      optimizer_(net_->parameters(),
                 torch::optim::AdamOptions(config.learning_rate).weight_decay(config.weight_decay)) {
  if (!(config.learning_rate > 0.0)) throw Error("BC: learning_rate must be positive");
  if (config.batch_size <= 0) throw Error("BC: batch_size must be positive");
  if (config.shards < 1 || config.shards > 64) {
    throw Error("BC: shards must lie in [1, 64], got " + std::to_string(config.shards));
  }
  for (int k = 1; k < config.shards; ++k) replicas_.push_back(ClonePolicyNet(net_));
}

double BcTrainer::Step(const torch::Tensor& goals, const torch::Tensor& states, const torch::Tensor& cells_in) {
  const int64_t k2 = int64_t(net_->config.grid) * net_->config.grid;
  if (!cells_in.defined() || cells_in.dim() != 1 || cells_in.size(0) != states.size(0) ||
      !(cells_in.scalar_type() == torch::kInt64 || cells_in.scalar_type() == torch::kInt32)) {
    throw Error("BC: cells must be int64 [B] with B = " + std::to_string(states.size(0)) + ", got " +
                (cells_in.defined() ? Shape(cells_in) + " " + c10::toString(cells_in.scalar_type()) : "undefined"));
  }
  if (cells_in.size(0) == 0) throw Error("BC: empty batch");
  const torch::Tensor cells = cells_in.to(torch::kInt64);
  const int64_t lo = cells.min().item<int64_t>(), hi = cells.max().item<int64_t>();
  if (lo < 0 || hi >= k2) {
    throw Error("BC: cells must lie in [0, " + std::to_string(k2) + "), got [" + std::to_string(lo) + ", " +
                std::to_string(hi) + "]");
  }
  const int64_t batch = cells.size(0);
  const int shards = static_cast<int>(std::min<int64_t>(config_.shards, batch));
  std::vector<PolicyNet> nets{net_};
  {
    torch::NoGradGuard no_grad;
    const auto src = net_->parameters();
    for (int k = 1; k < shards; ++k) {
      const auto dst = replicas_[k - 1]->parameters();
      for (std::size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
      nets.push_back(replicas_[k - 1]);
    }
  }
  // Part k: rows [k B / S, (k + 1) B / S). Its loss is its share of the batch mean, so the parts'
  // gradients add up to the whole batch's.
  std::vector<double> part_loss(shards, 0.0);
  RunParallel(shards, [&](int k, const std::atomic<bool>&) {
    const int64_t lo = batch * k / shards, hi = batch * (k + 1) / shards;
    PolicyNetImpl& net = *nets[k];
    net.train();
    net.zero_grad();
    // Cross-entropy through LogProb: without the [B, K*K] logit map (O(K) per row instead of O(K^2)).
    const torch::Tensor loss =
        -net.LogProb(goals.slice(0, lo, hi), states.slice(0, lo, hi), cells.slice(0, lo, hi)).sum() / double(batch);
    part_loss[k] = loss.item<double>();
    if (std::isfinite(part_loss[k])) loss.backward();
  });
  double value = 0.0;
  for (double v : part_loss) value += v;
  if (!std::isfinite(value)) {
    optimizer_.zero_grad();
    throw Error("BC: loss is " + std::to_string(value) + " at step " + std::to_string(steps_ + 1) +
                " (lower the learning rate or check the data)");
  }
  if (shards > 1) {
    torch::NoGradGuard no_grad;
    const auto params = net_->parameters();
    for (int k = 1; k < shards; ++k) {
      const auto part = nets[k]->parameters();
      for (std::size_t i = 0; i < params.size(); ++i) {
        if (!part[i].grad().defined()) continue;
        if (params[i].grad().defined()) {
          params[i].mutable_grad().add_(part[i].grad());
        } else {
          params[i].mutable_grad() = part[i].grad().clone();
        }
      }
    }
  }
  if (config_.grad_clip > 0.0) torch::nn::utils::clip_grad_norm_(net_->parameters(), config_.grad_clip);
  optimizer_.step();
  ++steps_;
  return value;
}

double BcTrainer::Accuracy(const torch::Tensor& goals, const torch::Tensor& states, const torch::Tensor& cells) const {
  const std::shared_ptr<PolicyNetImpl>& net = net_.ptr();
  const bool was_training = net->is_training();
  net->eval();
  double acc = 0.0;
  {
    torch::NoGradGuard no_grad;
    acc = CellAccuracy(net->forward(goals, states), cells, net->config.grid, 0);
  }
  net->train(was_training);
  return acc;
}

PolicyNet& BcTrainer::net() { return net_; }
int64_t BcTrainer::steps() const { return steps_; }
const BcConfig& BcTrainer::config() const { return config_; }

void BcTrainer::Save(const std::string& path) const {
  std::vector<std::pair<std::string, torch::Tensor>> tensors = NamedStateTensors(*net_);
  const auto& state = optimizer_.state();
  for (const auto& p : net_->named_parameters(true)) {
    auto it = state.find(AdamKey(p.value()));
    if (it == state.end()) continue;  // no step taken (or no gradient) yet: Adam starts it at zero
    const auto& s = static_cast<const torch::optim::AdamParamState&>(*it->second);
    const std::string base = kAdamPrefix + p.key() + "/";
    tensors.emplace_back(base + "exp_avg", s.exp_avg());
    tensors.emplace_back(base + "exp_avg_sq", s.exp_avg_sq());
    tensors.emplace_back(base + "step", torch::tensor(s.step(), torch::kInt64));
  }
  SaveTensorFile(path, tensors, Metadata(*net_, kTrainerFormat, steps_));
}

void BcTrainer::Load(const std::string& path) {
  Checkpoint ck = ReadCheckpoint(path);
  const std::string pre = "policy checkpoint '" + path + "': ";
  if (ck.format != kTrainerFormat) {
    throw Error(pre + "is a weights-only policy file (format \"" + ck.format +
                "\"), not a trainer checkpoint; use LoadPolicy for it");
  }
  CheckSameConfig(ck.config, net_->config, path);
  // Check every Adam tensor before changing anything.
  struct Restore {
    torch::Tensor param;
    torch::Tensor exp_avg, exp_avg_sq;
    int64_t step;
  };
  std::vector<Restore> restores;
  std::set<std::string> consumed;
  for (const auto& p : net_->named_parameters(true)) {
    const std::string base = kAdamPrefix + p.key() + "/";
    const bool any = ck.adam.count(base + "exp_avg") || ck.adam.count(base + "exp_avg_sq") || ck.adam.count(base + "step");
    if (!any) continue;
    Restore r{p.value(), {}, {}, 0};
    for (const char* field : {"exp_avg", "exp_avg_sq"}) {
      const std::string name = base + field;
      auto it = ck.adam.find(name);
      if (it == ck.adam.end()) throw Error(pre + "tensor '" + name + "' is missing (the Adam state is incomplete)");
      if (!it->second.sizes().equals(p.value().sizes()) || it->second.scalar_type() != p.value().scalar_type()) {
        throw Error(pre + "tensor '" + name + "' has shape " + Shape(it->second) + " " +
                    c10::toString(it->second.scalar_type()) + " but parameter '" + p.key() + "' is " +
                    Shape(p.value()) + " " + c10::toString(p.value().scalar_type()));
      }
      (std::string(field) == "exp_avg" ? r.exp_avg : r.exp_avg_sq) = it->second;
      consumed.insert(name);
    }
    const std::string step_name = base + "step";
    auto it = ck.adam.find(step_name);
    if (it == ck.adam.end()) throw Error(pre + "tensor '" + step_name + "' is missing (the Adam state is incomplete)");
    if (it->second.dim() != 0 || it->second.scalar_type() != torch::kInt64) {
      throw Error(pre + "tensor '" + step_name + "' must be a 0-d int64, got " + Shape(it->second) + " " +
                  c10::toString(it->second.scalar_type()));
    }
    r.step = it->second.item<int64_t>();
    consumed.insert(step_name);
    restores.push_back(std::move(r));
  }
  for (const auto& [name, t] : ck.adam) {
    if (!consumed.count(name)) throw Error(pre + "tensor '" + name + "' belongs to no model parameter");
  }
  LoadStateDict(*net_, ck.weights, path);  // checks every weight; writes nothing unless all pass
  auto& state = optimizer_.state();
  state.clear();
  for (Restore& r : restores) {
    auto s = std::make_unique<torch::optim::AdamParamState>();
    s->step(r.step);
    s->exp_avg(r.exp_avg.clone());
    s->exp_avg_sq(r.exp_avg_sq.clone());
    state[AdamKey(r.param)] = std::move(s);
  }
  steps_ = ck.steps;
}

void SavePolicy(const std::string& path, PolicyNet& net) {
  SaveStateDict(*net, path, Metadata(*net, kPolicyFormat, 0));
}

PolicyNet LoadPolicy(const std::string& path) {
  Checkpoint ck = ReadCheckpoint(path);
  PolicyNet net(ck.config, 0);
  LoadStateDict(*net, ck.weights, path);
  net->eval();
  return net;
}

double CellAccuracy(const torch::Tensor& logits, const torch::Tensor& cells, int grid, int tolerance) {
  if (logits.dim() != 2 || logits.size(1) != int64_t(grid) * grid || cells.dim() != 1 || cells.size(0) != logits.size(0)) {
    throw Error("policy accuracy: logits must be [B, " + std::to_string(grid * grid) + "] and cells [B], got " +
                Shape(logits) + " and " + Shape(cells));
  }
  if (logits.size(0) == 0) return 0.0;
  const torch::Tensor pred = logits.argmax(1), truth = cells.to(torch::kInt64);
  const torch::Tensor drow = (torch::div(pred, grid, "floor") - torch::div(truth, grid, "floor")).abs();
  const torch::Tensor dcol = (torch::remainder(pred, grid) - torch::remainder(truth, grid)).abs();
  return torch::maximum(drow, dcol).le(tolerance).to(torch::kFloat64).mean().item<double>();
}

}  // namespace lcagent::policy
