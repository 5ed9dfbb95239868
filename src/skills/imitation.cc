#include "skills/imitation.h"

#include <algorithm>
#include <cstring>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "core/error.h"
#include "core/rng.h"
#include "io/image_ops.h"
#include "io/video_reader.h"
#include "vlm/detector.h"

namespace lcagent::skills {

using namespace lcagent::agent;  // the layer below: configs, episodes, collectors, rewards
namespace {

std::string SequenceText(const std::vector<Caption>& seq) {
  std::string s;
  for (const Caption& c : seq) s += (s.empty() ? "'" : ", '") + CaptionText(c) + "'";
  return s.empty() ? "(empty)" : s;
}

}  // namespace

std::string VideoReading::Describe() const {
  std::string s = fmt::format("{}x{} at {:.3g} fps ({}), {} frames", width, height, fps, codec, frames.size());
  s += resized ? fmt::format(", resized to {} views of {}x{} (the VLM's input)", views, view_size, view_size)
               : fmt::format(", {} views of {}x{} (the VLM's input)", views, view_size, view_size);
  return s;
}

VideoReading ReadDemonstrationVideo(const vlm::Detector& detector, const std::string& path) {
  VideoReading r;
  r.path = path;
  r.view_size = detector.config().image_resolution;
  r.views = detector.config().num_views;
  VideoReader reader(path, r.views * r.view_size, r.view_size);
  r.width = reader.width();
  r.height = reader.height();
  r.fps = reader.fps();
  r.codec = reader.codec();
  r.resized = r.width != reader.out_width() || r.height != reader.out_height();
  RgbImage frame;
  while (reader.Next(frame)) r.frames.push_back(frame);
  if (r.frames.empty()) throw Error("video '" + path + "': it has no frames");
  const torch::Tensor text = detector.Embed(AllCaptionTexts());
  constexpr int kBatch = 64;
  const int64_t n = static_cast<int64_t>(r.frames.size());
  const int64_t view_bytes = int64_t(r.view_size) * r.view_size * 3;
  for (int64_t b0 = 0; b0 < n; b0 += kBatch) {
    const int64_t b = std::min<int64_t>(kBatch, n - b0);
    torch::Tensor images = torch::empty({b, r.views, r.view_size, r.view_size, 3}, torch::kUInt8);
    uint8_t* dst = images.data_ptr<uint8_t>();
    for (int64_t i = 0; i < b; ++i) {
      const std::vector<RgbImage> views = SplitHorizontally(r.frames[b0 + i], r.views);
      for (int v = 0; v < r.views; ++v) std::memcpy(dst + (i * r.views + v) * view_bytes, views[v].pixels.data(), view_bytes);
    }
    const torch::Tensor scores = vlm::Detector::Scores(detector.Embed(images), text).contiguous().to(torch::kFloat);
    const float* s = scores.data_ptr<float>();
    for (int64_t i = 0; i < b; ++i) {
      CaptionScores row{};
      std::copy_n(s + i * kNumCaptions, kNumCaptions, row.begin());
      r.scores.push_back(row);
    }
  }
  return r;
}

std::vector<Detection> DetectCaptions(const std::vector<CaptionScores>& scores, double gamma, int k) {
  if (k < 1) throw Error("the temporal filter needs k >= 1 frames, got " + std::to_string(k));
  std::vector<Detection> out;
  for (int c = 0; c < kNumCaptions; ++c) {
    int run = 0;
    for (size_t f = 0; f < scores.size(); ++f) {
      run = scores[f][c] > gamma ? run + 1 : 0;
      if (run == k) {
        out.push_back({c, static_cast<int>(f) - k + 1});
        break;
      }
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const Detection& a, const Detection& b) { return a.first_frame < b.first_frame; });
  return out;
}

std::vector<Caption> SubgoalSequence(const std::vector<Detection>& detections) {
  std::vector<Caption> out;
  for (const Detection& d : detections)
    if (d.first_frame > 0) out.push_back(AllCaptions()[d.caption]);
  return out;
}

std::vector<Caption> InitialCaptions(const std::vector<Detection>& detections) {
  std::vector<Caption> out;
  for (const Detection& d : detections)
    if (d.first_frame == 0) out.push_back(AllCaptions()[d.caption]);
  return out;
}

std::vector<Caption> FinalOnTop(const std::vector<CaptionScores>& scores, double gamma, int k) {
  std::vector<Caption> out;
  if (scores.empty()) return out;
  const size_t from = scores.size() > size_t(k) ? scores.size() - k : 0;
  for (int c = 0; c < kNumCaptions; ++c) {
    if (AllCaptions()[c].kind != CaptionKind::kOnTop) continue;
    bool all = true;
    for (size_t f = from; f < scores.size() && all; ++f) all = scores[f][c] > gamma;
    if (all) out.push_back(AllCaptions()[c]);
  }
  return out;
}

Task TaskOfSequence(const std::vector<Caption>& sequence) {
  if (sequence.empty()) throw Error("an empty sub-goal sequence is no task");
  std::vector<StackStep> steps;
  std::optional<Color> grasped;
  for (const Caption& c : sequence) {
    if (c.kind == CaptionKind::kOnTop) steps.push_back({c.object, c.support});
    if (c.kind == CaptionKind::kGrasping) grasped = c.object;
  }
  if (steps.empty()) return GraspTask(*grasped);
  try {
    return steps.size() == 1 ? StackTask(steps[0].object, steps[0].support) : SequenceTask(steps);
  } catch (const Error& e) {
    throw Error("the sub-goals read (" + SequenceText(sequence) + ") are placements that cannot be made one after another: " +
                e.what());
  }
}

bool SameCaptions(std::vector<Caption> a, std::vector<Caption> b) {
  auto key = [](const Caption& c) { return CaptionIndex(c); };
  auto less = [&](const Caption& x, const Caption& y) { return key(x) < key(y); };
  std::sort(a.begin(), a.end(), less);
  std::sort(b.begin(), b.end(), less);
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [&](auto& x, auto& y) { return key(x) == key(y); });
}

double Imitation::matched() const {
  if (reproductions.empty()) return 0;
  int n = 0;
  for (const Reproduction& r : reproductions) n += r.matches;
  return static_cast<double>(n) / reproductions.size();
}

nlohmann::json Imitation::ToJson(bool with_frames) const {
  using nlohmann::json;
  json detections_j = json::array();
  for (const Detection& d : detections) {
    detections_j.push_back({{"caption", CaptionText(AllCaptions()[d.caption])}, {"first_frame", d.first_frame},
                            {"seconds", reading.fps > 0 ? d.first_frame / reading.fps : 0.0}});
  }
  json reps = json::array();
  for (const Reproduction& r : reproductions) {
    json e = r.episode.ToJson(sequence);
    e["final_on_top"] = CaptionTexts(r.final_on_top);
    e["matches"] = r.matches;
    reps.push_back(e);
  }
  json j = {{"video",
             {{"path", reading.path}, {"width", reading.width}, {"height", reading.height}, {"fps", reading.fps},
              {"codec", reading.codec}, {"frames", reading.frames.size()}, {"resized", reading.resized},
              {"vlm_input", fmt::format("{} x {}x{}", reading.views, reading.view_size, reading.view_size)}}},
            {"gamma", gamma},
            {"k", k},
            {"detections", detections_j},
            {"initial", CaptionTexts(initial)},
            {"sequence", CaptionTexts(sequence)},
            {"demo_final_on_top", CaptionTexts(demo_final)},
            {"task", TaskText(task)},
            {"reproductions", reps},
            {"matched", matched()}};
  if (with_frames) {
    json frames = json::array();
    for (const CaptionScores& s : reading.scores) frames.push_back(std::vector<float>(s.begin(), s.end()));
    j["captions"] = AllCaptionTexts();
    j["frame_scores"] = frames;
  }
  return j;
}

Imitation ReadImitation(const SkillLibrary& library, const std::string& video, const ImitationConfig& config) {
  Imitation im;
  im.reading = ReadDemonstrationVideo(*library.detector, video);
  im.gamma = config.gamma < -1 ? library.detector->gamma() : config.gamma;
  im.k = config.k;
  im.detections = DetectCaptions(im.reading.scores, im.gamma, config.k);
  im.initial = InitialCaptions(im.detections);
  im.sequence = SubgoalSequence(im.detections);
  if (im.sequence.empty()) {
    throw Error(fmt::format("video '{}': no skill caption came to score over gamma {:.2f} in {} consecutive frames of its "
                            "{}{}; nothing to imitate, nothing executed (is it a demonstration in the basket? a lower "
                            "--k or --gamma reads more)",
                            video, im.gamma, config.k, im.reading.frames.size(),
                            im.initial.empty() ? "" : " (" + SequenceText(im.initial) + " held from the first frame on)"));
  }
  im.demo_final = FinalOnTop(im.reading.scores, im.gamma, config.k);
  im.task = TaskOfSequence(im.sequence);
  try {
    CheckPlanSkills(library, im.sequence);
  } catch (const Error& e) {
    throw Error("the demonstration's sub-goals (" + SequenceText(im.sequence) + "): " + e.what());
  }
  return im;
}

void Reproduce(Scheduler& scheduler, Imitation& im, const ImitationConfig& config,
               const std::function<ScheduleObserver(int k)>& observer) {
  for (int k = 0; k < config.episodes; ++k) {
    Reproduction r;
    r.episode = scheduler.Run(im.task, im.sequence, DeriveSeed(config.seed, k), observer ? observer(k) : nullptr);
    for (const Caption& c : r.episode.final_captions)
      if (c.kind == CaptionKind::kOnTop) r.final_on_top.push_back(c);
    r.matches = SameCaptions(r.final_on_top, im.demo_final);
    im.reproductions.push_back(std::move(r));
  }
}

}  // namespace lcagent::skills
