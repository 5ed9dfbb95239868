#include "vlm/shipped_vlms.h"

#include <filesystem>

#include "core/assets.h"

namespace lcagent::vlm {

const std::vector<ShippedVlm>& ShippedVlms() {
  static const std::vector<ShippedVlm> kRows = {
      {"embedded", "vlm", "3,000 plain renders of the tool, 40 epochs: what the agent, skills and curriculum use"},
      {"holders", "vlm_holders",
       "9,000 renders, 3 in 4 varied and half of those with a procedural holder in place of the tool, 20 epochs: "
       "reads demonstrations by a hand or a gripper it never saw (lcagent imitate)"},
  };
  return kRows;
}

std::string ResolveVlmDir(const std::string& given) {
  if (given.empty()) return AssetDir() + "/models/" + ShippedVlms().front().dir;
  std::error_code ec;
  if (std::filesystem::is_directory(given, ec)) return given;
  for (const ShippedVlm& row : ShippedVlms())
    if (given == row.name) return AssetDir() + "/models/" + row.dir;
  return given;
}

std::string ShippedVlmNames() {
  std::string names;
  for (const ShippedVlm& row : ShippedVlms()) names += std::string(names.empty() ? "" : ", ") + row.name;
  return names;
}

}  // namespace lcagent::vlm
