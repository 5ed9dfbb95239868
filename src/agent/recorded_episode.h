// Runs one episode while writing what the cameras see: PNG frames per env step and, optionally, an
// MP4 of the motion inside the steps. Shared by `lcagent episode` and `lcagent render`. Here in
// agent/ because it needs env/ (the episode, the renderer) and io/ (PNG, MP4), which env/ may not use.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "env/stack_env.h"

namespace lcagent::agent {

// What to run and where to write it.
struct RecordingSpec {
  StackEnvConfig env;
  Task task;
  uint64_t seed = 0;
  std::vector<Action> actions;  // scripted actions; when empty, `random_steps` uniform random ones
  int random_steps = 0;
  std::string out_dir;
  bool video = true;
  int video_scale = 2;       // upscale of the tiled 256x128 frame
  int video_every = 8;       // physics steps per video frame (2 ms each)
  bool shadows = false;
};

// Runs the episode (stops at success or horizon), writes <out>/step_NN_<camera>.png for the reset
// state and every step, <out>/episode.mp4, <out>/episode.json (actions, captions, rewards) and
// returns that JSON. Creates <out> (and parents). Throws lcagent::Error naming the path when <out>
// exists as a file or cannot be made, or any file (frame, video, episode.json) cannot be written;
// scripted actions outside the workspace are refused before anything is written.
nlohmann::json RecordEpisode(const RecordingSpec& spec);

}  // namespace lcagent::agent
