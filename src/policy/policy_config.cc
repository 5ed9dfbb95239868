#include "policy/policy_config.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "core/config_json.h"
#include "core/error.h"

namespace lcagent::policy {

void PolicyConfig::Validate() const {
  auto fail = [](const std::string& what) { throw Error("policy config: " + what); };
  if (goal_dim <= 0) fail("goal_dim must be positive, got " + std::to_string(goal_dim));
  if (width <= 0) fail("width must be positive, got " + std::to_string(width));
  if (layers < 0) fail("layers must be >= 0, got " + std::to_string(layers));
  if (heads <= 0 || width % heads != 0) {
    fail("heads (" + std::to_string(heads) + ") must be positive and divide width (" + std::to_string(width) + ")");
  }
  if (grid <= 0 || grid > 1024) fail("grid must lie in [1, 1024], got " + std::to_string(grid));
  if (!(workspace_half > 0.0 && std::isfinite(workspace_half))) {
    fail("workspace_half must be a positive length in metres, got " + std::to_string(workspace_half));
  }
  if (fourier_bands <= 0 || fourier_bands > 64) fail("fourier_bands must lie in [1, 64], got " + std::to_string(fourier_bands));
  if (!pointer_head() && !grid_head() && !mixture_head()) {
    fail("head must be pointer, grid or mixture, got '" + head + "'");
  }
  if (components < 1 || components > 16) fail("components must lie in [1, 16], got " + std::to_string(components));
  if (!(type_init >= 0.0 && type_init <= 10.0)) fail("type_init must lie in [0, 10], got " + std::to_string(type_init));
}

nlohmann::json PolicyConfigToJson(const PolicyConfig& c) { return FieldsToJson(c); }

PolicyConfig PolicyConfigFromJson(const nlohmann::json& j, const std::string& source) {
  PolicyConfig c;
  FieldsFromJson(j, c, "policy config " + source);
  try {
    c.Validate();
  } catch (const Error& e) {
    throw Error(std::string(e.what()) + " (in " + source + ")");
  }
  return c;
}

}  // namespace lcagent::policy
