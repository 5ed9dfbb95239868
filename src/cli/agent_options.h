// The flags of an agent run that `train` and `curriculum` share (one place, so a new setting is
// one line here for both), bound to an AgentConfig.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "agent/agent_config.h"

namespace lcagent::cli {

// Adds --actors ... --seed (everything but the task, the reward source, the budget and the
// directories) to `sub`, bound to `c`'s fields. Without `task_flags`, the flags that only a task
// run uses (--env-share, --plan-order, --async-bc, --planner, --planner-model) are left out.
void AddAgentOptions(CLI::App& sub, agent::AgentConfig& c, bool task_flags = true);

// --bc-symmetry and --bc-shift (BC augmentation, policy/scene_symmetry.h), bound to the two fields.
void AddBcAugmentOptions(CLI::App& sub, bool& symmetry, int& shift);
// --policy-head, --mixture-components and --type-init, bound to `p`'s fields.
void AddPolicyHeadOptions(CLI::App& sub, policy::PolicyConfig& p);

// "42%" for 0.42, "-" for NaN (rates in progress lines and tables).
std::string Percent(double v);

// Adds --reuse on|off bound to `reuse`.
CLI::Option* AddReuseOption(CLI::App& sub, bool& reuse, const char* help);

}  // namespace lcagent::cli
