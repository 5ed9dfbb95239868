#include "agent/recorded_episode.h"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>

#include "agent/scene_recorder.h"
#include "core/error.h"
#include "core/rng.h"
#include "core/files.h"
#include "env/annotator.h"
#include "env/sparseness.h"
#include "io/image_ops.h"
#include "io/png.h"

namespace lcagent::agent {
namespace {

std::string StepName(int step) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "step_%02d", step);
  return buf;
}

nlohmann::json ObjectsJson(const WorldState& s) {
  nlohmann::json j;
  for (Color c : kAllColors) j[std::string(ColorName(c))] = s.object(c).pos;
  j["tool"] = s.tool_pos;
  j["held"] = s.held == kNothingHeld ? nlohmann::json(nullptr) : nlohmann::json(ColorName(static_cast<Color>(s.held)));
  return j;
}

nlohmann::json CaptionsJson(const WorldState& s) {
  return CaptionTexts(TrueCaptions(s));
}

// Creates `dir` (and parents); throws lcagent::Error when it exists as a file or cannot be made.
void MakeOutputDir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir) && !fs::is_directory(dir)) throw Error("output '" + dir + "' exists and is not a directory");
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create output directory '" + dir + "': " + ec.message());
}

}  // namespace

nlohmann::json RecordEpisode(const RecordingSpec& spec) {
  MakeOutputDir(spec.out_dir);
  StackEnv env(spec.env, spec.task);
  // Validate scripted actions before anything runs, so a bad one fails before files are written.
  for (const Action& a : spec.actions) env.CheckAction(a);
  SceneRecording recording;
  recording.render.shadows = spec.shadows;
  recording.scale = spec.video_scale;
  if (spec.video) recording.video = spec.out_dir + "/episode.mp4";
  SceneRecorder recorder(env.model(), recording);
  if (spec.video) {
    env.set_physics_observer([&](const mjModel* m, const mjData* d) { recorder.AddToVideo(recorder.Frame(m, d)); },
                             spec.video_every);
  }
  nlohmann::json steps = nlohmann::json::array();
  auto write_frames = [&](int step) {
    const auto images = recorder.Views(env.model(), env.data());
    for (size_t c = 0; c < images.size(); ++c) {
      WritePng(spec.out_dir + "/" + StepName(step) + "_" + recording.render.cameras[c] + ".png", images[c]);
    }
    WritePng(spec.out_dir + "/" + StepName(step) + "_both.png", Upscale(TileHorizontally(images), 2));
  };
  env.Reset(spec.seed);
  write_frames(0);
  steps.push_back({{"step", 0}, {"captions", CaptionsJson(env.state())}, {"state", ObjectsJson(env.state())}});
  std::mt19937_64 rng(DeriveSeed(spec.seed, 1));  // not the scene's stream
  const int n = spec.actions.empty() ? spec.random_steps : static_cast<int>(spec.actions.size());
  bool solved = false;
  for (int k = 0; k < n && !env.done(); ++k) {
    const Action a = spec.actions.empty() ? RandomAction(env.config(), rng) : spec.actions[k];
    const StepResult r = env.Step(a);
    solved = r.solved;
    write_frames(k + 1);
    const char* prim = r.primitive == Primitive::kPlace ? "place" : r.primitive == Primitive::kPick ? "pick" : "pick (nothing)";
    steps.push_back({{"step", k + 1}, {"action", {a.x, a.y}}, {"primitive", prim}, {"reward", r.reward},
                     {"physics_steps", r.physics_steps}, {"captions", CaptionsJson(env.state())},
                     {"state", ObjectsJson(env.state())}});
  }
  if (spec.video) {
    env.set_physics_observer(nullptr);
    recorder.Close();
  }
  nlohmann::json j = {{"task", TaskText(spec.task)}, {"seed", spec.seed}, {"solved", solved},
                      {"out_dir", spec.out_dir},     {"steps", steps},    {"renderer", recorder.vendor()}};
  if (const VideoWriter* video = recorder.video()) {
    j["video"] = {{"path", video->path()}, {"encoder", video->encoder()}, {"frames", video->frames()}};
  }
  WriteTextFile(spec.out_dir + "/episode.json", j.dump(2) + "\n");
  return j;
}

}  // namespace lcagent::agent
