#include "nn/state_dict_loader.h"

#include <torch/torch.h>

#include "core/error.h"
#include "core/text.h"

namespace lcagent {
namespace {

std::string SizesString(torch::IntArrayRef sizes) {
  return ShapeText(std::vector<std::int64_t>(sizes.begin(), sizes.end()));
}

std::string DtypeString(torch::ScalarType t) { return c10::toString(t); }

// Up to `limit` names from `names`, comma-separated, with "..." when there are more.
std::string Sample(const std::vector<std::string>& names, std::size_t limit = 8) {
  std::string s;
  for (std::size_t i = 0; i < names.size() && i < limit; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > limit) s += ", ... (" + std::to_string(names.size()) + " in all)";
  return s;
}

}  // namespace

std::vector<std::pair<std::string, torch::Tensor>> NamedStateTensors(const torch::nn::Module& module,
                                                                     const TensorNameMap& map_name) {
  std::vector<std::pair<std::string, torch::Tensor>> out;
  for (const auto& p : module.named_parameters(true)) out.emplace_back(map_name ? map_name(p.key()) : p.key(), p.value());
  for (const auto& b : module.named_buffers(true)) out.emplace_back(map_name ? map_name(b.key()) : b.key(), b.value());
  return out;
}

StateDictLoadReport LoadStateDict(torch::nn::Module& module, const TensorMap& tensors, const std::string& source,
                                  const StateDictLoadOptions& options) {
  struct Pending {
    std::string module_name;
    std::string file_name;
    torch::Tensor target;
    const torch::Tensor* value;
  };
  std::vector<Pending> plan;
  std::set<std::string> consumed;
  StateDictLoadReport report;
  std::vector<std::pair<std::string, torch::Tensor>> targets;
  for (const auto& p : module.named_parameters(true)) targets.emplace_back(p.key(), p.value());
  for (const auto& b : module.named_buffers(true)) targets.emplace_back(b.key(), b.value());

  const std::string pre = "loading weights from '" + source + "': ";
  std::vector<std::string> missing;
  for (auto& [module_name, target] : targets) {
    const std::string file_name = options.map_name ? options.map_name(module_name) : module_name;
    std::string used = file_name;
    auto it = tensors.find(file_name);
    if (it == tensors.end()) {
      auto alias = options.aliases.find(file_name);
      if (alias != options.aliases.end()) {
        used = alias->second;
        it = tensors.find(used);
        if (it != tensors.end()) report.aliased.push_back(module_name);
      }
    }
    if (it == tensors.end()) {
      missing.push_back(file_name == module_name ? file_name : file_name + " (parameter " + module_name + ")");
      continue;
    }
    const torch::Tensor& v = it->second;
    const std::string who = "tensor '" + used + "' (model parameter '" + module_name + "')";
    if (!v.sizes().equals(target.sizes())) {
      throw Error(pre + who + " has shape " + SizesString(v.sizes()) + " but the model expects " +
                  SizesString(target.sizes()) + "; the file was written for a different model configuration");
    }
    if (v.scalar_type() != target.scalar_type()) {
      const bool convertible = options.convert_float && torch::isFloatingType(v.scalar_type()) &&
                               torch::isFloatingType(target.scalar_type());
      if (!convertible) {
        throw Error(pre + who + " has dtype " + DtypeString(v.scalar_type()) + " but the model expects " +
                    DtypeString(target.scalar_type()) +
                    (torch::isFloatingType(v.scalar_type()) && torch::isFloatingType(target.scalar_type())
                         ? " (enable float conversion to cast it)"
                         : ""));
      }
    }
    // A weight file is outside input: NaN or infinite weights would load silently and make every
    // output NaN (a diverged training run, a damaged or crafted file); refuse them here, by name.
    if (torch::isFloatingType(v.scalar_type()) && v.numel() > 0) {
      const int64_t bad = torch::logical_not(torch::isfinite(v)).sum().item<int64_t>();
      if (bad > 0) {
        throw Error(pre + who + " holds " + std::to_string(bad) + " NaN or infinite value(s) of " +
                    std::to_string(v.numel()) + "; the file is damaged or was written by a training run that "
                    "diverged: use another weights file");
      }
    }
    consumed.insert(used);
    plan.push_back({module_name, used, target, &v});
  }
  if (!missing.empty()) {
    std::vector<std::string> unconsumed;
    for (const auto& [name, t] : tensors)
      if (!consumed.count(name)) unconsumed.push_back(name);
    throw Error(pre + std::to_string(missing.size()) + " model tensor(s) missing from the file: " + Sample(missing) +
                (unconsumed.empty() ? std::string() : "; unused file tensors: " + Sample(unconsumed)) +
                "; is it the right weights file for this model?");
  }
  std::vector<std::string> unused;
  for (const auto& [name, t] : tensors) {
    if (consumed.count(name)) continue;
    if (options.allow_unused.count(name)) {
      report.unused.push_back(name);
    } else {
      unused.push_back(name);
    }
  }
  if (!unused.empty()) {
    throw Error(pre + std::to_string(unused.size()) + " file tensor(s) not used by the model: " + Sample(unused) +
                "; the file has layers this model configuration lacks (check the config)");
  }
  torch::NoGradGuard no_grad;
  for (Pending& p : plan) {
    p.target.copy_(p.value->to(p.target.scalar_type()));
    ++report.loaded;
  }
  return report;
}

StateDictLoadReport LoadStateDictFile(torch::nn::Module& module, const std::string& path,
                                      const StateDictLoadOptions& options) {
  return LoadStateDict(module, LoadTensorFile(path), path, options);
}

void SaveStateDict(const torch::nn::Module& module, const std::string& path,
                   const std::map<std::string, std::string>& metadata, const TensorNameMap& map_name) {
  SaveTensorFile(path, NamedStateTensors(module, map_name), metadata);
}

}  // namespace lcagent
