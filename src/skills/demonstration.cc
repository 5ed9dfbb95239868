#include "skills/demonstration.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "agent/scene_recorder.h"
#include "core/files.h"
#include "core/error.h"
#include "env/annotator.h"
#include "env/expert.h"
#include "io/png.h"

namespace lcagent::skills {
namespace {

// Writes the frames of one demonstration as the env's physics observer sees them.
class Recorder {
 public:
  Recorder(const DemoSpec& spec, StackEnv& env)
      : spec_(spec), env_(env), pose_(env.model()),
        recorder_(env.model(), Recording(spec)), last_(MakeData(env.model())),
        scratch_(MakeData(env.model())) {
    for (int i = 0; i < kNumColors; ++i) {
      const int body = RequireId(env.model(), mjOBJ_BODY, std::string(ColorName(kAllColors[i])));
      qpos_[i] = env.model()->jnt_qposadr[env.model()->body_jntadr[body]];
      body_[i] = body;
    }
    tool_body_ = RequireId(env.model(), mjOBJ_BODY, "tool");
  }

  // The reset scene, held.
  void Start() {
    mj_copyData(last_.get(), env_.model(), env_.data());
    for (int i = 0; i < spec_.hold_frames; ++i) Emit(env_.data(), env_.state());
  }

  void OnPhysics(const mjModel* m, const mjData* d) {
    const WorldState s = env_.ObserveState();
    const double* p0 = Tool(last_.get());
    const double* p1 = Tool(d);
    if (std::hypot(p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]) > kJump) Travel(m, d, s);
    const double target = s.held != kNothingHeld ? 1.0 : 0.0;
    if (grip_ != target) {
      for (int i = 1; i <= spec_.grip_frames; ++i) {
        grip_ = target > 0 ? double(i) / spec_.grip_frames : 1.0 - double(i) / spec_.grip_frames;
        Emit(d, s);
      }
      grip_ = target;
    } else {
      Emit(d, s);
    }
    mj_copyData(last_.get(), m, d);
  }

  // The final scene, held.
  void Finish() {
    for (int i = 0; i < spec_.hold_frames; ++i) Emit(env_.data(), env_.state());
    recorder_.Close();
  }

  std::vector<std::array<bool, kNumCaptions>>& truth() { return truth_; }
  const std::string& encoder() const { return recorder_.video()->encoder(); }
  int width() const { return recorder_.width(); }
  int height() const { return recorder_.height(); }

  static agent::SceneRecording Recording(const DemoSpec& spec) {
    agent::SceneRecording r;
    r.video = spec.out;
    r.scale = spec.scale;
    r.fps = spec.fps;
    return r;
  }

 private:
  // A tool move longer than this between two frames is the env's kinematic travel.
  static constexpr double kJump = 0.02;

  const double* Tool(const mjData* d) const { return d->xpos + 3 * tool_body_; }

  void Emit(const mjData* d, const WorldState& s) {
    const mjModel* m = pose_.Pose(grip_);
    const RgbImage frame = recorder_.Frame(m, d);
    recorder_.AddToVideo(frame);
    if (!spec_.frames_dir.empty() && truth_.size() % std::max(1, spec_.frames_every) == 0) {
      WritePng(spec_.frames_dir + "/frame_" + std::to_string(1000 + truth_.size()).substr(1) + ".png", frame);
    }
    truth_.push_back(CaptionLabels(s, spec_.env.on_top));
  }

  // Frames along up, across, down from the last frame's tool position to d's, with the held object
  // (if any) carried at its offset from the tool; the end point itself is d's frame, drawn next.
  void Travel(const mjModel* m, const mjData* d, const WorldState& s) {
    const double* a = Tool(last_.get());
    const double* b = Tool(d);
    const double top = std::max(a[2], b[2]);
    const std::array<std::array<double, 3>, 4> corners = {{{a[0], a[1], a[2]}, {a[0], a[1], top}, {b[0], b[1], top},
                                                            {b[0], b[1], b[2]}}};
    std::array<double, 3> len{};
    double total = 0;
    for (int k = 0; k < 3; ++k) {
      len[k] = std::hypot(corners[k + 1][0] - corners[k][0], corners[k + 1][1] - corners[k][1],
                          corners[k + 1][2] - corners[k][2]);
      total += len[k];
    }
    const int n = std::max(3, static_cast<int>(std::ceil(total / (spec_.travel_speed / spec_.fps))));
    std::array<double, 3> offset{};
    if (s.held != kNothingHeld) {
      for (int k = 0; k < 3; ++k) offset[k] = last_->xpos[3 * body_[s.held] + k] - a[k];
    }
    mj_copyData(scratch_.get(), m, last_.get());
    for (int i = 1; i < n; ++i) {
      double along = total * i / n;
      int seg = 0;
      while (seg < 2 && along > len[seg]) along -= len[seg++];
      const double t = len[seg] > 0 ? along / len[seg] : 1.0;
      double p[3];
      for (int k = 0; k < 3; ++k) p[k] = corners[seg][k] + t * (corners[seg + 1][k] - corners[seg][k]);
      std::copy_n(p, 3, scratch_->mocap_pos + 3 * m->body_mocapid[tool_body_]);
      if (s.held != kNothingHeld) {
        for (int k = 0; k < 3; ++k) scratch_->qpos[qpos_[s.held] + k] = p[k] + offset[k];
      }
      mj_kinematics(m, scratch_.get());
      Emit(scratch_.get(), s);
    }
  }

  const DemoSpec& spec_;
  StackEnv& env_;
  GripPose pose_;
  agent::SceneRecorder recorder_;
  MjDataPtr last_, scratch_;
  std::array<int, kNumColors> qpos_{}, body_{};
  int tool_body_ = -1;
  double grip_ = 0;
  std::vector<std::array<bool, kNumCaptions>> truth_;
};

}  // namespace

std::string DemoSidecarPath(const std::string& video) {
  return std::filesystem::path(video).replace_extension(".json").string();
}

std::vector<Caption> DemoResult::TruthSequence() const {
  std::vector<std::pair<int, int>> first;  // (frame, caption)
  for (int c = 0; c < kNumCaptions; ++c) {
    for (size_t f = 0; f < truth.size(); ++f) {
      if (truth[f][c]) {
        first.emplace_back(static_cast<int>(f), c);
        break;
      }
    }
  }
  std::sort(first.begin(), first.end());
  std::vector<Caption> out;
  for (const auto& [frame, c] : first) out.push_back(AllCaptions()[c]);
  return out;
}

std::vector<Caption> DemoResult::FinalOnTop() const {
  std::vector<Caption> out;
  if (truth.empty()) return out;
  for (int c = 0; c < kNumCaptions; ++c) {
    if (truth.back()[c] && AllCaptions()[c].kind == CaptionKind::kOnTop) out.push_back(AllCaptions()[c]);
  }
  return out;
}

nlohmann::json DemoResult::ToJson(const DemoSpec& spec) const {
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& t : truth) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < kNumCaptions; ++c)
      if (t[c]) row.push_back(c);
    frames.push_back(row);
  }
  const std::vector<std::string> captions = AllCaptionTexts();
  return {{"command", spec.command},
          {"task", TaskText(spec.task)},
          {"embodiment", EmbodimentOf(spec.embodiment).name},
          {"seed", spec.seed},
          {"video", video},
          {"encoder", encoder},
          {"width", width},
          {"height", height},
          {"fps", spec.fps},
          {"frames", truth.size()},
          {"solved", solved},
          {"env_steps", env_steps},
          {"plan", CaptionTexts(plan)},
          {"truth_sequence", CaptionTexts(TruthSequence())},
          {"final_on_top", CaptionTexts(FinalOnTop())},
          {"captions", captions},
          {"truth", frames}};
}

DemoResult RecordDemonstration(const DemoSpec& spec) {
  if (spec.scale < 1) throw Error("the demonstration's scale must be at least 1");
  if (spec.fps < 1) throw Error("the demonstration's frame rate must be at least 1");
  if (spec.travel_speed <= 0) throw Error("the demonstration's travel speed must be positive");
  StackEnvConfig env_config = spec.env;
  env_config.scene_path = EmbodimentScenePath(spec.embodiment);
  StackEnv env(env_config, spec.task);
  env.Reset(spec.seed);
  DemoResult result;
  result.video = spec.out;
  result.sidecar = DemoSidecarPath(spec.out);
  result.plan = DecomposeTask(spec.task);
  if (!spec.frames_dir.empty()) std::filesystem::create_directories(spec.frames_dir);
  Recorder recorder(spec, env);
  recorder.Start();
  env.set_physics_observer([&](const mjModel* m, const mjData* d) { recorder.OnPhysics(m, d); }, spec.physics_every);
  while (!env.done()) {
    const std::optional<Action> action = ExpertAction(spec.task, env.state(), env_config.on_top);
    if (!action) break;
    const StepResult r = env.Step(*action);
    ++result.env_steps;
    result.solved = r.solved;
  }
  result.solved = TaskSolved(spec.task, env.state(), env_config.on_top);
  env.set_physics_observer(nullptr);
  recorder.Finish();
  result.truth = std::move(recorder.truth());
  result.encoder = recorder.encoder();
  result.width = recorder.width();
  result.height = recorder.height();
  WriteFileAtomically(result.sidecar, result.ToJson(spec).dump(1) + "\n");
  return result;
}

}  // namespace lcagent::skills
