// Learning from observation (paper, section 5.4): a demonstration video read into sub-goals by the
// VLM, then reproduced by the learned skills from a new start.
//
// Reading: every frame is decoded and resized to the VLM's input (its views side by side, as the
// cameras are tiled in lcagent's videos), embedded, and scored against the 9 skill captions. A
// caption is detected where its cosine exceeds gamma in at least k consecutive frames (a temporal
// filter against flicker); the detected captions in the order of their first such frame are the
// sub-goal sequence (the paper's chronological list of the sub-goals the expert encountered). The
// demonstration's final configuration is the set of "on top" captions over gamma in each of its
// last k frames.
// Reproducing: the scheduler executes the sequence (closed-loop by default) from a new start until
// the placements the sequence ends in hold; a reproduction matches when its final "on top"
// relations (the annotator's) are the demonstration's.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "skills/scheduler.h"
#include "core/caption.h"
#include "core/image.h"
#include "core/task.h"

namespace lcagent::vlm {
class Detector;
}

namespace lcagent::skills {

// Per frame, the VLM's cosine with each caption in AllCaptions() order.
using CaptionScores = std::array<float, kNumCaptions>;

// A demonstration video as the VLM saw it.
struct VideoReading {
  std::string path, codec;
  int width = 0, height = 0;       // the video's own frame size
  double fps = 0;
  int view_size = 0, views = 0;    // the VLM's input: views x (view_size x view_size)
  bool resized = false;            // the video's frames were not views x view_size wide, view_size high
  std::vector<RgbImage> frames;    // at the VLM's input size, views side by side
  std::vector<CaptionScores> scores;
  // "512x256 at 30 fps (h264), resized to 2 views of 128x128 (the VLM's input)" and the like.
  std::string Describe() const;
};

// Decodes a video (io/video_reader.h), resizes its frames to the detector's input and scores them.
// Throws lcagent::Error naming the file when it is not a video or has no frames.
VideoReading ReadDemonstrationVideo(const vlm::Detector& detector, const std::string& path);

// A caption detected in a video.
struct Detection {
  int caption = 0;       // index in AllCaptions()
  int first_frame = 0;   // first frame of its first run of >= k frames over gamma
};

// The captions whose score exceeds gamma in at least k consecutive frames, ordered by first_frame
// (ties in AllCaptions() order). k >= 1.
std::vector<Detection> DetectCaptions(const std::vector<CaptionScores>& scores, double gamma, int k);

// The sub-goal sequence of the detections: their captions in order, leaving out those detected from
// the video's first frame on, which held before the demonstrator did anything (the paper's list is
// of the sub-goals the expert encountered, not of the scene it started from).
std::vector<Caption> SubgoalSequence(const std::vector<Detection>& detections);

// The captions detected from the first frame on (the start, as the VLM saw it).
std::vector<Caption> InitialCaptions(const std::vector<Detection>& detections);

// The "on top" captions over gamma in every one of the last k frames (all frames if fewer).
std::vector<Caption> FinalOnTop(const std::vector<CaptionScores>& scores, double gamma, int k);

// The task whose success is the sequence's placements, to end the scheduled episode: its "on top"
// captions in order as stack steps; with none, grasping its last grasped object. Throws
// lcagent::Error naming the sequence when the placements cannot be made one after another (e.g.
// a support moved later) or the sequence is empty.
Task TaskOfSequence(const std::vector<Caption>& sequence);

// True when the two lists hold the same captions (in any order).
bool SameCaptions(std::vector<Caption> a, std::vector<Caption> b);

struct ImitationConfig {
  int k = 3;                     // consecutive frames a caption must hold
  double gamma = -2;             // < -1: the VLM's own
  SchedulerConfig scheduler{true, 5, 3};  // closed-loop by default
  uint64_t seed = 9000001;       // reproduction k starts from StackEnv::Reset(DeriveSeed(seed, k))
  int episodes = 1;              // reproductions from different starts
};

// One reproduction of a demonstration.
struct Reproduction {
  ScheduledEpisode episode;
  std::vector<Caption> final_on_top;   // annotator, at the end
  bool matches = false;                // final_on_top is the demonstration's
};

// A demonstration read and reproduced.
struct Imitation {
  VideoReading reading;
  double gamma = 0;
  int k = 0;
  std::vector<Detection> detections;
  std::vector<Caption> initial;        // detected from the first frame: the start, not sub-goals
  std::vector<Caption> sequence;       // the sub-goals read
  std::vector<Caption> demo_final;     // the demonstration's final "on top" relations (VLM)
  Task task;                           // TaskOfSequence(sequence)
  std::vector<Reproduction> reproductions;
  // Fraction of reproductions that match.
  double matched() const;
  // Summary; with `with_frames` every frame's scores too.
  nlohmann::json ToJson(bool with_frames) const;
};

// Reads `video` with the library's VLM and checks that the sequence can be executed: throws
// lcagent::Error when no sub-goal is ever detected (nothing to imitate), when the sequence's
// placements cannot be made, or when it needs a skill the library never learned.
Imitation ReadImitation(const SkillLibrary& library, const std::string& video, const ImitationConfig& config);

// Executes the sequence config.episodes times from new starts; `observer(k)` may give a frame
// observer for reproduction k.
void Reproduce(Scheduler& scheduler, Imitation& imitation, const ImitationConfig& config,
               const std::function<ScheduleObserver(int k)>& observer = nullptr);

}  // namespace lcagent::skills
