// `lcagent eval RUN`: what a trained policy does: success rate and a breakdown of its picks and places.
#include <algorithm>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "agent/behaviour.h"
#include "agent/collect_infer.h"
#include "agent/recorded_episode.h"
#include "cli/commands.h"
#include "core/error.h"
#include "core/task.h"
#include "policy/action_grid.h"

namespace lcagent::cli {

void AddEvalCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string run;
    int episodes = 100;
    uint64_t seed = 7000001;
    bool sample = false;
    int horizon = 0;
    std::string video;
    int video_episodes = 3;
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
  sub->add_option("--video", opt->video,
                  "Directory for the first --video-episodes episodes: episode_NN/episode.mp4 and a PNG per step each");
  sub->add_option("--video-episodes", opt->video_episodes, "Episodes written with --video")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    auto run = agent::CollectInferRun::Open(opt->run, opt->horizon);
    const std::string& dir = run->dir();
    policy::ActConfig act = run->config().act;
    act.greedy = !opt->sample;
    const auto episodes = run->Rollouts(act, opt->seed, opt->episodes);
    const agent::BehaviourCounts c = agent::CountBehaviour(episodes);
    // The episodes replayed from their reset seeds and actions (the env is deterministic), filmed.
    nlohmann::json videos = nlohmann::json::array();
    const policy::ActionGrid grid = run->grid();
    for (int k = 0; !opt->video.empty() && k < std::min<int>(opt->video_episodes, episodes.size()); ++k) {
      agent::RecordingSpec spec;
      spec.env = run->config().env;
      spec.task = ParseTask(run->config().task);
      spec.seed = episodes[k].reset_seed;
      for (int32_t cell : episodes[k].cells) {
        const auto xy = grid.CenterOf(cell);
        spec.actions.push_back({xy[0], xy[1]});
      }
      spec.out_dir = fmt::format("{}/episode_{:02d}", opt->video, k);
      agent::RecordEpisode(spec);
      videos.push_back(spec.out_dir + "/episode.mp4");
    }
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
                              {"steps", c.steps}, {"picks", picks}, {"places", places}, {"videos", videos}};
    PrintResult(global, j,
                fmt::format("eval {} (round {}, {} policy): {}\n", dir, run->history().back().round,
                            opt->sample ? "sampled" : "greedy", run->config().task) +
                    agent::FormatBehaviour(c));
  });
}

}  // namespace lcagent::cli
