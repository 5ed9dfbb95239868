// Targets of `lcagent bench`; each adds one sub-subcommand to the bench command.
#pragma once

#include <vector>

#include "cli/command.h"
#include "core/stats.h"

namespace lcagent::cli {

// {"min": ..., "median": ..., "max": ...}: how a target's --json reports repeated measurements.
nlohmann::json SpreadJson(const Spread& s);

// Every bench target, in --help order.
const std::vector<CommandEntry>& AllBenchTargets();

// `lcagent bench env`: env steps/s with and without rendering, thread scaling, raw mj_step rate.
void AddBenchEnvTarget(CLI::App& bench, const GlobalOptions& global);

// `lcagent bench planner`: T5 runtime tokens/s (fixture model) and a FLOPs-scaled flan-t5-base estimate.
void AddBenchPlannerTarget(CLI::App& bench, const GlobalOptions& global);

// `lcagent bench vlm`: VLM images/s embedded at batch 1 and 256, training samples/s.
void AddBenchVlmTarget(CLI::App& bench, const GlobalOptions& global);
// `lcagent bench policy`: PolicyActor::Act latency (kernel vs torch forward) and BC samples/s.
void AddBenchPolicyTarget(CLI::App& bench, const GlobalOptions& global);
// `lcagent bench train`: Collect & Infer loop env steps/s against the env's own share, BC samples/s, time shares.
void AddBenchTrainTarget(CLI::App& bench, const GlobalOptions& global);
// `lcagent bench store`: lifelong-store extraction speed per embedding source, bytes per stored step.
void AddBenchStoreTarget(CLI::App& bench, const GlobalOptions& global);

}  // namespace lcagent::cli
