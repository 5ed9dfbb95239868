// Command-line options shared by the env-driven subcommands (task, seed, horizon, workspace).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "core/task.h"
#include "env/stack_env.h"

namespace lcagent::cli {

// Raw option values; Resolve() turns them into checked library types.
struct EnvOptions {
  std::string task = "Stack the red object on the blue object";
  uint64_t seed = 0;
  int horizon = StackEnvConfig{}.horizon;
  double workspace_half = StackEnvConfig{}.workspace_half;
  std::string scene;

  // Registers --task, --seed, --horizon, --workspace, --scene on `sub`.
  void Add(CLI::App& sub, bool with_task = true);
  // The parsed task (throws lcagent::Error on bad text).
  Task ParsedTask() const;
  // The env configuration.
  StackEnvConfig Config() const;
};

// "1.2e+03"-style short number formatting for tables.
std::string Sci(double x);

}  // namespace lcagent::cli
