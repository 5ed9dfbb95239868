#include "cli/env_options.h"

#include <cmath>
#include <cstdio>

namespace lcagent::cli {

void EnvOptions::Add(CLI::App& sub, bool with_task) {
  if (with_task) {
    sub.add_option("--task", task, "Task in the paper's words, e.g. \"Grasp the red object\", "
                                   "\"Stack the red object on the blue object\", \"Stack all three objects\"")
        ->capture_default_str();
  }
  sub.add_option("--seed", seed, "Random seed (same seed, same numbers)")->capture_default_str();
  sub.add_option("--horizon", horizon, "Env steps per episode")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--workspace", workspace_half, "Half-width of the square action workspace (m)")
      ->capture_default_str();
  sub.add_option("--scene", scene, "MJCF scene file (default: assets/stack_scene.xml)");
}

Task EnvOptions::ParsedTask() const { return ParseTask(task); }

StackEnvConfig EnvOptions::Config() const {
  StackEnvConfig c;
  c.scene_path = scene;
  c.horizon = horizon;
  c.workspace_half = workspace_half;
  return c;
}

std::string Sci(double x) {
  if (!std::isfinite(x)) return "inf";
  char buf[32];
  std::snprintf(buf, sizeof(buf), x >= 1e4 || (x > 0 && x < 1e-2) ? "%.2e" : "%.1f", x);
  return buf;
}

}  // namespace lcagent::cli
