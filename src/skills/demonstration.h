// Demonstration videos for imitation (paper, section 5.4): the scripted expert (env/expert.h)
// carries out a command in the basket, acted by the robot's tool or by a human hand
// (env/embodiment.h), and both cameras are written side by side to a video, as `lcagent render`
// lays them, with a JSON sidecar of what the annotator knew at every frame.
//
// Frames: every `physics_every` physics steps of each pick and place (descent, grasp, lift,
// placing, release, settling), the fingers closing over a few frames at a grasp and opening at a
// release, and the free-space travel the env makes in one kinematic jump (nothing can be hit up
// there) drawn as a path up, across and down at `travel_speed`: so the demonstrator approaches,
// grasps, carries and sets down on screen instead of teleporting. The first and last frames are
// held. The env's physics is untouched by all of this: the hand scene has the tool's contact geometry.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/caption.h"
#include "core/task.h"
#include "env/embodiment.h"
#include "env/stack_env.h"

namespace lcagent::skills {

struct DemoSpec {
  std::string command;              // the command's words (recorded; `task` is what is carried out)
  Task task;
  Embodiment embodiment = Embodiment::kHand;
  uint64_t seed = 0;                // the start: StackEnv::Reset(seed)
  std::string out;                  // the video (.mp4); the sidecar is the same path with .json
  int scale = 2;                    // pixels per camera pixel (2: 512 x 256, as lcagent render)
  int fps = 30;
  int physics_every = 10;           // physics steps per frame inside a pick or place
  double travel_speed = 0.5;        // m/s of the drawn free-space travel
  int grip_frames = 6;              // frames of the fingers closing (or opening)
  int hold_frames = 15;             // the first and the last frame are shown this often
  std::string frames_dir;           // non-empty: also every frames_every-th frame as PNG here
  int frames_every = 5;
  StackEnvConfig env;               // scene_path is set from the embodiment
};

struct DemoResult {
  std::string video, sidecar, encoder;
  std::vector<Caption> plan;        // DecomposeTask(task): what the expert shows, in order
  bool solved = false;
  int env_steps = 0;
  int width = 0, height = 0;
  std::vector<std::array<bool, kNumCaptions>> truth;  // per frame, AllCaptions() order
  // The captions in the order they first became true (the annotator's reading of the demonstration).
  std::vector<Caption> TruthSequence() const;
  // The "on top" captions true in the last frame.
  std::vector<Caption> FinalOnTop() const;
  nlohmann::json ToJson(const DemoSpec& spec) const;
};

// Records a demonstration of `spec` (video and sidecar). Throws lcagent::Error naming the problem
// (an unwritable path, no EGL); a demonstration whose expert fails is still written, with solved false.
DemoResult RecordDemonstration(const DemoSpec& spec);

// The sidecar path of a demonstration video: the extension replaced by .json.
std::string DemoSidecarPath(const std::string& video);

}  // namespace lcagent::skills
