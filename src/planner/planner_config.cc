// ApplyPlannerConfig (planner/planner_registry.h): the [planner] table of a TOML file, apart from
// the registry, whose backends need libtorch, so that the fuzz target of the config readers
// (tests/fuzz/) drives the reader as the CLI runs it.
#include <string>

#include <toml++/toml.h>

#include "core/config_toml.h"
#include "core/error.h"
#include "planner/planner_registry.h"

namespace lcagent {

void ApplyPlannerConfig(const std::string& toml_path, PlannerOptions* options) {
  toml::table root;
  try {
    root = toml::parse_file(toml_path);
  } catch (const toml::parse_error& e) {
    throw Error("config '" + toml_path + "': " + std::string(e.description()));
  }
  // Only the [planner] table is this file's for the planner's options: another table (a [train]
  // meant for lcagent train) or a top-level key would otherwise be ignored without a word.
  for (const auto& [key, value] : root) {
    if (key.str() != "planner") {
      throw Error("config '" + toml_path + "': unknown " + (value.is_table() ? "table [" : "key '") +
                  std::string(key.str()) + (value.is_table() ? "]" : "'") +
                  "; this command reads only the [planner] table");
    }
  }
  const toml::table* t = root["planner"].as_table();
  if (!t) return;
  FieldsFromToml(*t, *options, "config '" + toml_path + "'", "planner.");
}

}  // namespace lcagent
