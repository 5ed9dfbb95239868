#include "nn/optim_state.h"

#include <algorithm>
#include <map>
#include <set>

#include <torch/torch.h>

#include "core/error.h"

namespace lcagent {
namespace {

// Adam keys its state by the parameter's TensorImpl address, as text (libtorch's convention).
std::string StateKey(const torch::Tensor& p) { return c10::guts::to_string(p.unsafeGetTensorImpl()); }

const char* const kFields[] = {"step", "exp_avg", "exp_avg_sq", "max_exp_avg_sq"};

}  // namespace

void AppendAdamState(const torch::optim::Adam& optimizer, const torch::nn::Module& module, const std::string& prefix,
                     NamedTensors& out) {
  const auto& state = optimizer.state();
  for (const auto& p : module.named_parameters(true)) {
    auto it = state.find(StateKey(p.value()));
    if (it == state.end()) continue;
    const auto& s = static_cast<const torch::optim::AdamParamState&>(*it->second);
    const std::string base = prefix + p.key() + "/";
    out.emplace_back(base + "step", torch::tensor(s.step(), torch::kInt64).reshape({}));
    out.emplace_back(base + "exp_avg", s.exp_avg().detach().clone());
    out.emplace_back(base + "exp_avg_sq", s.exp_avg_sq().detach().clone());
    if (s.max_exp_avg_sq().defined()) out.emplace_back(base + "max_exp_avg_sq", s.max_exp_avg_sq().detach().clone());
  }
}

void RestoreAdamState(torch::optim::Adam& optimizer, const torch::nn::Module& module, const TensorMap& tensors,
                      const std::string& prefix, const std::string& source) {
  const std::string pre = "optimiser state in '" + source + "': ";
  const TensorMap entries = WithPrefix(tensors, prefix);
  // Group the entries by parameter and check every name.
  std::map<std::string, std::map<std::string, torch::Tensor>> by_param;
  for (const auto& [name, t] : entries) {
    const auto slash = name.rfind('/');
    const std::string field = slash == std::string::npos ? "" : name.substr(slash + 1);
    if (std::find(std::begin(kFields), std::end(kFields), field) == std::end(kFields)) {
      throw Error(pre + "tensor '" + prefix + name + "' is not an Adam state field (step, exp_avg, exp_avg_sq, max_exp_avg_sq)");
    }
    by_param[name.substr(0, slash)][field] = t;
  }
  const auto params = module.named_parameters(true);
  std::set<std::string> names;
  for (const auto& p : params) names.insert(p.key());
  for (const auto& [name, fields] : by_param) {
    if (!names.count(name)) throw Error(pre + "state for '" + name + "', which the model has no parameter of");
  }
  const auto& defaults = static_cast<const torch::optim::AdamOptions&>(optimizer.defaults());
  // Build everything first, then replace the optimiser's state (all or nothing).
  std::vector<std::pair<std::string, std::unique_ptr<torch::optim::AdamParamState>>> built;
  for (const auto& p : params) {
    auto it = by_param.find(p.key());
    if (it == by_param.end()) continue;
    const auto& f = it->second;
    for (const char* need : {"step", "exp_avg", "exp_avg_sq"}) {
      if (!f.count(need)) throw Error(pre + "'" + prefix + p.key() + "/" + need + "' is missing");
    }
    if (defaults.amsgrad() && !f.count("max_exp_avg_sq")) {
      throw Error(pre + "'" + prefix + p.key() + "/max_exp_avg_sq' is missing (the optimiser uses amsgrad)");
    }
    const torch::Tensor& step = f.at("step");
    if (step.numel() != 1 || step.scalar_type() != torch::kInt64) {
      throw Error(pre + "'" + prefix + p.key() + "/step' must be one int64, got " + c10::toString(step.scalar_type()) +
                  " " + c10::str(step.sizes()));
    }
    auto state = std::make_unique<torch::optim::AdamParamState>();
    state->step(step.item<int64_t>());
    for (const char* field : {"exp_avg", "exp_avg_sq", "max_exp_avg_sq"}) {
      auto ft = f.find(field);
      if (ft == f.end()) continue;
      const torch::Tensor& v = ft->second;
      if (!v.sizes().equals(p.value().sizes()) || v.scalar_type() != p.value().scalar_type()) {
        throw Error(pre + "'" + prefix + p.key() + "/" + field + "' is " + c10::toString(v.scalar_type()) + " " +
                    c10::str(v.sizes()) + " but the parameter is " + c10::toString(p.value().scalar_type()) + " " +
                    c10::str(p.value().sizes()) + " (checkpoint of a different model?)");
      }
      torch::Tensor copy = v.to(p.value().device()).clone();
      if (std::string(field) == "exp_avg") state->exp_avg(copy);
      else if (std::string(field) == "exp_avg_sq") state->exp_avg_sq(copy);
      else if (defaults.amsgrad()) state->max_exp_avg_sq(copy);
    }
    built.emplace_back(StateKey(p.value()), std::move(state));
  }
  auto& state = optimizer.state();
  for (const auto& p : params) state.erase(StateKey(p.value()));
  for (auto& [key, s] : built) state[key] = std::move(s);
}

torch::Tensor GeneratorState(const torch::Generator& generator) { return generator.get_state().clone(); }

void RestoreGeneratorState(torch::Generator& generator, const torch::Tensor& state, const std::string& source) {
  const torch::Tensor expected = generator.get_state();
  if (state.scalar_type() != torch::kUInt8 || !state.sizes().equals(expected.sizes())) {
    throw Error("generator state in '" + source + "' is " + c10::toString(state.scalar_type()) + " " +
                c10::str(state.sizes()) + ", expected uint8 " + c10::str(expected.sizes()));
  }
  try {
    generator.set_state(state.contiguous());
  } catch (const c10::Error& e) {
    throw Error("generator state in '" + source + "' is invalid: " + e.what_without_backtrace());
  }
}

TensorMap WithPrefix(const TensorMap& tensors, const std::string& prefix) {
  TensorMap out;
  for (auto it = tensors.lower_bound(prefix); it != tensors.end() && it->first.compare(0, prefix.size(), prefix) == 0; ++it) {
    out.emplace(it->first.substr(prefix.size()), it->second);
  }
  return out;
}

}  // namespace lcagent
