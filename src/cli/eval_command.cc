// `lcagent eval RUN`: what a trained policy does: success rate and a breakdown of its picks and places.
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "agent/behaviour.h"
#include "agent/collect_infer.h"
#include "cli/commands.h"
#include "core/error.h"

namespace lcagent::cli {

void AddEvalCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string run;
    int episodes = 100;
    uint64_t seed = 7000001;
    bool sample = false;
    int horizon = 0;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "eval", "Run a trained policy (a run directory of lcagent train): success rate and what its picks and places did");
  sub->add_option("run", opt->run,
                  "Run directory (lcagent train --out; default: the shipped stack policy, assets/models/policy_stack)");
  sub->add_option("--episodes", opt->episodes, "Episodes")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--seed", opt->seed, "Episode k resets with DeriveSeed(seed, k)")->capture_default_str();
  sub->add_flag("--sample", opt->sample,
                "Sample actions as the actors do while training (the run's temperature and epsilon) instead of argmax");
  sub->add_option("--horizon", opt->horizon,
                  "Episode step limit (default: the run's; e.g. the scheduler's budget, to compare with lcagent run)")
      ->check(CLI::NonNegativeNumber);
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    auto run = agent::CollectInferRun::Open(opt->run, opt->horizon);
    const std::string& dir = run->dir();
    policy::ActConfig act = run->config().act;
    act.greedy = !opt->sample;
    const auto episodes = run->Rollouts(act, opt->seed, opt->episodes);
    const agent::BehaviourCounts c = agent::CountBehaviour(episodes);
    nlohmann::json places = nlohmann::json::object();
    for (Color col : kAllColors) {
      const int i = ColorIndex(col);
      nlohmann::json on = nlohmann::json::object();
      for (Color d : kAllColors) {
        if (d != col) on[std::string(ColorName(d))] = c.place_on[i][ColorIndex(d)];
      }
      places[std::string(ColorName(col))] = {{"on", on}, {"elsewhere", c.place_elsewhere[i]},
                                             {"in_place", c.place_in_place[i]}};
    }
    nlohmann::json picks = nlohmann::json::object();
    picks["nothing"] = c.pick_nothing;
    for (Color col : kAllColors) picks[std::string(ColorName(col))] = c.picks[ColorIndex(col)];
    const nlohmann::json j = {{"run", dir}, {"task", run->config().task},
                              {"policy", opt->sample ? "sampled" : "greedy"}, {"round", run->history().back().round},
                              {"episodes", c.episodes}, {"success", c.episodes ? double(c.solved) / c.episodes : 0.0},
                              {"steps", c.steps}, {"picks", picks}, {"places", places}};
    PrintResult(global, j,
                fmt::format("eval {} (round {}, {} policy): {}\n", dir, run->history().back().round,
                            opt->sample ? "sampled" : "greedy", run->config().task) +
                    agent::FormatBehaviour(c));
  });
}

}  // namespace lcagent::cli
