// `lcagent render`: PNG frames of both cameras and an MP4 of one episode, so a person can look.
#include <sstream>

#include "agent/recorded_episode.h"
#include "cli/commands.h"
#include "cli/env_options.h"
#include "core/error.h"
#include "core/text.h"

namespace lcagent::cli {
namespace {

// Parses --actions "x,y;x,y;..." (semicolons or spaces between pairs); throws lcagent::Error quoting the bad pair.
std::vector<Action> ParseActions(const std::string& text) {
  std::string t = text;
  for (char& ch : t)
    if (ch == ';') ch = ' ';
  std::vector<Action> out;
  for (const std::string& pair : SplitWords(t)) {
    const size_t comma = pair.find(',');
    try {
      if (comma == std::string::npos) throw std::invalid_argument("no comma");
      size_t used_x = 0, used_y = 0;
      const double x = std::stod(pair.substr(0, comma), &used_x);
      const double y = std::stod(pair.substr(comma + 1), &used_y);
      if (used_x != comma || used_y != pair.size() - comma - 1) throw std::invalid_argument("trailing");
      out.push_back({x, y});
    } catch (const std::logic_error&) {
      throw Error("cannot read action '" + pair + "': write actions as x,y pairs in metres separated by "
                  "';' or spaces, e.g. \"0.05,-0.02;0.1,0.03\"");
    }
  }
  if (out.empty()) throw Error("no actions given: write x,y pairs, e.g. \"0.05,-0.02;0.1,0.03\"");
  return out;
}

}  // namespace

void AddRenderCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    EnvOptions env;
    std::string actions;
    int random = 0;
    std::string out = "out/render";
    bool no_video = false;
    bool shadows = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("render", "Render an episode: PNG frames of both cameras and an MP4 video");
  opt->env.Add(*sub);
  sub->add_option("--actions", opt->actions, "Scripted actions as x,y pairs in metres, e.g. \"0.05,-0.02;0.1,0.03\"");
  sub->add_option("--random", opt->random, "Without --actions: this many uniform random actions")->capture_default_str();
  sub->add_option("--out", opt->out, "Output directory")->capture_default_str();
  sub->add_flag("--no-video", opt->no_video, "Write PNG frames only");
  sub->add_flag("--shadows", opt->shadows, "Render shadows (slower on software GL)");
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    agent::RecordingSpec spec;
    spec.env = opt->env.Config();
    spec.task = opt->env.ParsedTask();
    spec.seed = opt->env.seed;
    if (!opt->actions.empty()) spec.actions = ParseActions(opt->actions);
    spec.random_steps = opt->actions.empty() ? (opt->random > 0 ? opt->random : spec.env.horizon) : 0;
    spec.out_dir = opt->out;
    spec.video = !opt->no_video;
    spec.shadows = opt->shadows;
    const nlohmann::json j = agent::RecordEpisode(spec);
    std::ostringstream human;
    for (const auto& step : j["steps"]) {
      human << "step " << step["step"].get<int>();
      if (step.contains("action")) {
        human << "  " << step["primitive"].get<std::string>() << " at (" << step["action"][0].get<double>() << ", "
              << step["action"][1].get<double>() << ")  reward " << step["reward"].get<double>();
      }
      human << "  captions: " << (step["captions"].empty() ? "none" : step["captions"].dump()) << "\n";
    }
    human << "wrote " << j["steps"].size() << " frames per camera to " << opt->out << "/";
    if (j.contains("video")) human << " and " << j["video"]["path"].get<std::string>() << " (" << j["video"]["encoder"].get<std::string>() << ")";
    human << "\n";
    PrintResult(global, j, human.str());
  });
}

}  // namespace lcagent::cli
