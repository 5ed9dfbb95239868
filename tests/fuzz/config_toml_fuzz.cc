// Fuzz target: a TOML config file's [planner] table through ApplyPlannerConfig
// (planner/planner_registry.h, what `--config` reads): toml++'s parser, then the field list's
// reader (core/config_toml.h). Options that read must write (FieldsToToml) to a file that reads
// back to the same options.
#include <cstdint>
#include <sstream>

#include <toml++/toml.h>

#include "core/config_toml.h"
#include "fuzz_common.h"
#include "planner/planner_registry.h"

namespace {

// The [planner] table of `options` as a TOML file's text.
std::string TomlText(const lcagent::PlannerOptions& options) {
  toml::table root;
  root.insert("planner", lcagent::FieldsToToml(options));
  std::ostringstream text;
  text << root;
  return text.str();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  const std::string path = fuzz::ScratchFile("config.toml", data, size);
  PlannerOptions options;
  try {
    ApplyPlannerConfig(path, &options);
  } catch (const Error&) {
    return 0;
  }
  const std::string text = TomlText(options);
  PlannerOptions back;
  fuzz::Must("planner options written as TOML read back", [&] {
    ApplyPlannerConfig(fuzz::ScratchFile("again.toml", reinterpret_cast<const uint8_t*>(text.data()), text.size()), &back);
  });
  fuzz::Check(TomlText(back) == text, "planner options round trip through TOML");
  return 0;
}
