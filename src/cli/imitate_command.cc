// `lcagent imitate --skills SKILLS/ --video demo.mp4`: read a demonstration video into sub-goals
// with the VLM and reproduce it with the learned skills from a new start (agent/imitation.h).
#include <algorithm>
#include <memory>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "skills/imitation.h"
#include "agent/scene_recorder.h"
#include "cli/commands.h"
#include "core/error.h"
#include "io/image_ops.h"
#include "io/png.h"
#include "io/video_writer.h"
#include "vlm/shipped_vlms.h"

namespace lcagent::cli {
namespace {

// The demonstration (top) over the first reproduction (bottom), each with a text band, as a video
// and as a strip of key frames.
class ImitationPictures {
 public:
  ImitationPictures(const skills::Imitation& im, const mjModel* model) : im_(im), recorder_(model, Recording()) {}

  skills::ScheduleObserver Observer() {
    return [this](const mjModel* m, const mjData* d, const skills::ScheduleStatus& s) {
      const int n = static_cast<int>(im_.sequence.size());
      std::string line = s.subgoal < n ? fmt::format("sub-goal {}/{}: {} (VLM {:.2f})", s.subgoal + 1, n,
                                                     CaptionText(im_.sequence[s.subgoal]), s.score)
                                       : "sequence done";
      if (s.done) line = s.outcome;
      const bool key = (s.step == 0 && rep_.empty()) || s.step_end || s.done;
      rep_.push_back({recorder_.Frame(m, d), fmt::format("reproduction, step {}", s.step), line, key});
    };
  }

  void WriteVideo(const std::string& path) const {
    const int n = static_cast<int>(std::max(im_.reading.frames.size(), rep_.size()));
    const int fps = im_.reading.fps >= 1 ? static_cast<int>(im_.reading.fps + 0.5) : 30;
    std::unique_ptr<VideoWriter> writer;
    for (int i = 0; i < n; ++i) {
      const RgbImage frame = TileVertically({Demo(std::min<int>(i, im_.reading.frames.size() - 1), 2),
                                             Rep(std::min<int>(i, rep_.size() - 1), 2)});
      if (!writer) writer = std::make_unique<VideoWriter>(path, frame.width, frame.height, fps);
      writer->AddFrame(frame);
    }
    if (writer) writer->Close();
  }

  // Top row: the demonstration's first frame, each detection's frame, its last frame; bottom row:
  // the reproduction's start and the end of each step.
  void WriteStrip(const std::string& path) const {
    std::vector<int> demo_frames = {0};
    for (const skills::Detection& d : im_.detections) demo_frames.push_back(d.first_frame + im_.k - 1);
    demo_frames.push_back(static_cast<int>(im_.reading.frames.size()) - 1);
    std::vector<RgbImage> top, bottom;
    for (int f : demo_frames) top.push_back(Demo(f, 1));
    for (size_t i = 0; i < rep_.size(); ++i)
      if (rep_[i].key) bottom.push_back(Rep(static_cast<int>(i), 1));
    std::vector<RgbImage> rows = {TileHorizontally(top)};
    if (!bottom.empty()) rows.push_back(TileHorizontally(bottom));
    WritePng(path, TileVertically(rows));
  }

 private:
  struct RepFrame {
    RgbImage image;
    std::string title, line;
    bool key = false;
  };

  RgbImage Demo(int f, int scale) const {
    std::string read = "read: nothing yet";
    for (const skills::Detection& d : im_.detections) {
      if (d.first_frame + im_.k - 1 <= f) read = "read: " + CaptionText(AllCaptions()[d.caption]);
    }
    return Band(Upscale(im_.reading.frames[f], scale),
                {fmt::format("demonstration, frame {}/{}", f + 1, im_.reading.frames.size()), read}, scale);
  }
  RgbImage Rep(int i, int scale) const {
    if (i < 0) return Band(recorder_.Blank(scale), {"reproduction", ""}, scale);
    return Band(Upscale(rep_[i].image, scale), {rep_[i].title, rep_[i].line}, scale);
  }
  RgbImage Band(const RgbImage& image, const std::vector<std::string>& lines, int scale) const {
    return recorder_.WithBand(image, lines, scale);
  }
  // The reproduction's views at 1x (the strip's scale; the video upscales them).
  static agent::SceneRecording Recording() {
    agent::SceneRecording r;
    r.scale = 1;
    return r;
  }

  const skills::Imitation& im_;
  agent::SceneRecorder recorder_;
  std::vector<RepFrame> rep_;
};

}  // namespace

void AddImitateCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string skills, video, vlm, out_video, strip;
    bool open_loop = false, log_frames = false;
    skills::ImitationConfig config;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "imitate", "Read a demonstration video into sub-goals with the VLM and reproduce it with learned skills");
  sub->add_option("--skills", opt->skills,
                  "Skills directory (lcagent train-skills --out; default: the shipped skills, assets/models/skills, "
                  "trained with the holders VLM that reads hands)");
  sub->add_option("--video", opt->video, "The demonstration (any size and frame rate FFmpeg reads; lcagent demo-video)")
      ->required();
  sub->add_option("--k", opt->config.k, "Consecutive frames a caption must score over gamma to count (flicker filter)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--gamma", opt->config.gamma, "Detection threshold on the cosine (default: the VLM's)");
  sub->add_option("--seed", opt->config.seed, "Reproduction k starts from reset seed DeriveSeed(seed, k)")
      ->capture_default_str();
  sub->add_option("--episodes", opt->config.episodes, "Reproductions (from different starts)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_flag("--open-loop", opt->open_loop, "Run the sequence open-loop (the paper's scheduler) instead of closed-loop");
  sub->add_option("--skill-steps", opt->config.scheduler.skill_step_limit, "Steps a skill may act per attempt")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--retries", opt->config.scheduler.max_retries, "Closed-loop: re-entries and retries allowed")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--out-video", opt->out_video, "MP4 of the demonstration above its first reproduction");
  sub->add_option("--strip", opt->strip, "PNG strip: the demonstration's key frames over the reproduction's steps");
  sub->add_option("--vlm", opt->vlm, "VLM directory or shipped name (" + vlm::ShippedVlmNames() + "; default: the skills'; must be the same weights)");
  sub->add_flag("--log-frames", opt->log_frames, "With --json: every frame's score of every caption");
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    skills::ImitationConfig config = opt->config;
    config.scheduler.recover = !opt->open_loop;
    const skills::SkillLibrary lib = skills::LoadSkillLibrary(opt->skills, opt->vlm);
    skills::Imitation im = skills::ReadImitation(lib, opt->video, config);
    const std::string mode = config.scheduler.recover ? "closed-loop" : "open-loop";
    std::ostringstream read;
    read << fmt::format("{}: {}\nsub-goals read (gamma {:.2f}, k {}):", opt->video, im.reading.Describe(), im.gamma, im.k);
    int number = 0;
    for (const skills::Detection& d : im.detections) {
      if (d.first_frame == 0) continue;  // the start: listed below, not a sub-goal
      read << fmt::format("\n  {}. frame {}{}: {}", ++number, d.first_frame,
                          im.reading.fps > 0 ? fmt::format(" ({:.2f} s)", d.first_frame / im.reading.fps) : "",
                          CaptionText(AllCaptions()[d.caption]));
    }
    for (const Caption& c : im.initial) read << "\n  (true from the first frame, the start, not a sub-goal: " << CaptionText(c) << ")";
    std::string final_text;
    for (const Caption& c : im.demo_final) final_text += "\n  " + CaptionText(c);
    read << "\nthe demonstration ends with:" << (final_text.empty() ? " no object on another" : final_text);
    spdlog::info("{}", read.str());

    skills::Scheduler scheduler(lib, config.scheduler);
    std::unique_ptr<ImitationPictures> pictures;
    if (!opt->out_video.empty() || !opt->strip.empty())
      pictures = std::make_unique<ImitationPictures>(im, scheduler.model());
    skills::Reproduce(scheduler, im, config, [&](int k) -> skills::ScheduleObserver {
      return k == 0 && pictures ? pictures->Observer() : nullptr;
    });
    if (pictures && !opt->out_video.empty()) pictures->WriteVideo(opt->out_video);
    if (pictures && !opt->strip.empty()) pictures->WriteStrip(opt->strip);

    nlohmann::json j = im.ToJson(opt->log_frames);
    j["mode"] = mode;
    j["skills"] = lib.dir;
    j["seed"] = config.seed;
    if (!opt->out_video.empty()) j["out_video"] = opt->out_video;
    if (!opt->strip.empty()) j["strip"] = opt->strip;
    std::ostringstream human;
    human << fmt::format("imitate: {} sub-goals read, executed {} by {} from {} new start{}: {} of {} match the "
                         "demonstration's final configuration",
                         im.sequence.size(), mode, lib.dir, config.episodes, config.episodes > 1 ? "s" : "",
                         static_cast<int>(im.matched() * im.reproductions.size() + 0.5), im.reproductions.size());
    for (size_t k = 0; k < im.reproductions.size() && k < 5; ++k) {
      const skills::Reproduction& r = im.reproductions[k];
      std::string fin;
      for (const Caption& c : r.final_on_top) fin += (fin.empty() ? "" : "; ") + CaptionText(c);
      human << fmt::format("\n  start {}: {} after {} steps ({}); ends with: {}", k, r.matches ? "matches" : "differs",
                           r.episode.steps.size(), skills::ScheduleEndName(r.episode.end),
                           fin.empty() ? "no object on another" : fin);
    }
    if (!opt->out_video.empty()) human << "\nvideo: " << opt->out_video;
    if (!opt->strip.empty()) human << "\nstrip: " << opt->strip;
    human << "\n";
    PrintResult(global, j, human.str());
  });
}

}  // namespace lcagent::cli
