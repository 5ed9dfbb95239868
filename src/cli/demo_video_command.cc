// `lcagent demo-video --command "<command>" --embodiment hand|tool|gripper --seed S --out demo.mp4`: a
// scripted expert's demonstration for `lcagent imitate` (agent/demonstration.h).
#include <memory>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "skills/demonstration.h"
#include "cli/commands.h"
#include "core/error.h"
#include "planner/template_planner.h"

namespace lcagent::cli {

void AddDemoVideoCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string command, embodiment = "hand";
    skills::DemoSpec spec;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "demo-video", "Record a scripted expert carrying out a command, by a human hand or the robot's tool, as a video");
  sub->add_option("--command", opt->command, "The command, e.g. \"Stack all three objects\"")->required();
  std::string names;
  for (const EmbodimentEntry& e : AllEmbodiments()) names += fmt::format("\n  {}: {}", e.name, e.description);
  sub->add_option("--embodiment", opt->embodiment, "Who acts:" + names)->capture_default_str();
  sub->add_option("--seed", opt->spec.seed, "The start (StackEnv reset seed)")->capture_default_str();
  sub->add_option("--out", opt->spec.out, "Video file (.mp4); the annotator's truth per frame goes beside it as .json")
      ->required();
  sub->add_option("--scale", opt->spec.scale, "Pixels per camera pixel (2: 512x256)")->capture_default_str()
      ->check(CLI::Range(1, 8));
  sub->add_option("--fps", opt->spec.fps, "Frames per second")->capture_default_str()->check(CLI::Range(1, 240));
  sub->add_option("--travel-speed", opt->spec.travel_speed, "Speed of the drawn free-space travel (m/s)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--frames", opt->spec.frames_dir, "Also write every 5th frame as a PNG into this directory");
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    skills::DemoSpec spec = opt->spec;
    spec.command = opt->command;
    spec.embodiment = ParseEmbodiment(opt->embodiment);
    try {
      spec.task = UnderstandInstruction(opt->command);
    } catch (const Error& e) {
      throw Error("cannot demonstrate '" + opt->command + "': " + e.what());
    }
    const skills::DemoResult r = skills::RecordDemonstration(spec);
    nlohmann::json j = r.ToJson(spec);
    j.erase("truth");
    j["sidecar"] = r.sidecar;
    std::ostringstream human;
    human << fmt::format("demo-video: {} by the {}: {} in {} env steps; {} frames ({}x{} at {} fps, {})\n",
                         opt->command, opt->embodiment, r.solved ? "solved" : "NOT solved", r.env_steps,
                         r.truth.size(), r.width, r.height, spec.fps, r.encoder);
    human << "  sub-goals as the annotator saw them:";
    for (const Caption& c : r.TruthSequence()) human << "\n    - " << CaptionText(c);
    human << fmt::format("\nvideo: {}\ntruth per frame: {}\n", r.video, r.sidecar);
    PrintResult(global, j, human.str());
    if (!r.solved) throw Error("the expert did not solve '" + opt->command + "' from seed " +
                               std::to_string(spec.seed) + " (the video shows its attempt; try another seed)");
  });
}

}  // namespace lcagent::cli
