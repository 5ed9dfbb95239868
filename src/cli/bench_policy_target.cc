// `lcagent bench policy`: the actors' batch-1 action latency (plain-C++ kernel against the torch
// forward) and BC training samples/s, at the agent's default policy and BC settings.
#include <cstdio>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <spdlog/spdlog.h>

#include "agent/agent_config.h"
#include "cli/bench_targets.h"
#include "policy/policy_bench.h"

namespace lcagent::cli {

void AddBenchPolicyTarget(CLI::App& bench, const GlobalOptions& global) {
  auto opt = std::make_shared<policy::PolicyBenchConfig>();
  opt->bc = agent::AgentBcDefaults();
  CLI::App* sub = bench.add_subcommand("policy", "Policy action latency (kernel vs torch, batch 1) and BC samples/s");
  sub->add_option("--seconds", opt->seconds, "Seconds per measurement")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--batch", opt->bc.batch_size, "BC samples per step")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--shards", opt->bc.shards, "BC data-parallel parts (one thread each)")->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--seed", opt->seed, "Seed of the random weights and states")->capture_default_str();
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    spdlog::info("{:.1f} s per measurement...", opt->seconds);
    const policy::PolicyBenchResult r = policy::RunPolicyBench(*opt);
    const nlohmann::json j = {{"parameters", r.parameters},
                              {"act_us", r.act_us},
                              {"act_cpu_us", r.act_cpu_us},
                              {"torch_forward_us", r.torch_forward_us},
                              {"bc_batch", opt->bc.batch_size},
                              {"bc_shards", opt->bc.shards},
                              {"bc_samples_per_s", r.bc_samples_per_s}};
    PrintResult(global, j,
                fmt::format("policy ({} parameters): Act {:.1f} us per call ({:.1f} us thread CPU; torch forward at batch 1 "
                            "{:.1f} us), BC {:.0f} samples/s at batch {} on {} shard(s)\n",
                            r.parameters, r.act_us, r.act_cpu_us, r.torch_forward_us, r.bc_samples_per_s,
                            opt->bc.batch_size, opt->bc.shards));
  });
}

}  // namespace lcagent::cli
