#include "agent/collector.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>

#include <torch/torch.h>

#include "core/error.h"
#include "core/files.h"
#include "core/parallel.h"
#include "core/rng.h"
#include "env/annotator.h"
#include "policy/policy_actor.h"
#include "vlm/detector.h"

namespace lcagent::agent {
namespace {

using Clock = std::chrono::steady_clock;

// torch::set_num_threads also resizes libtorch's shared pthreadpool, which is not safe to do from
// two threads at once (a VLM run crashed with SIGSEGV after 9 rounds); actors take turns.
void SetActorThreads() {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  torch::set_num_threads(1);
}

// EGL context creation and destruction touch Mesa's per-process state; actors do them one at a
// time. (VLM runs died with SIGSEGV inside swrast_dri.so, at the same address each time, about once
// in 20-40 runs while each round's new actor threads took the contexts over; since then every
// context stays current on the one persistent thread that created it, see ThreadCollector.)
std::mutex& EglMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

CollectStats& CollectStats::operator+=(const CollectStats& o) {
  env_steps += o.env_steps;
  wall_s += o.wall_s;
  env_s += o.env_s;
  policy_s += o.policy_s;
  render_s += o.render_s;
  embed_s += o.embed_s;
  frames_embedded += o.frames_embedded;
  return *this;
}

struct ThreadCollector::Worker {
  std::unique_ptr<StackEnv> env;
  std::unique_ptr<Renderer> renderer;  // created on first use (only embedding requests render)
  std::vector<uint8_t> views;          // rendered views of the current episode, [T+1, V, H, W, 3]
};

ThreadCollector::ThreadCollector(const mjModel* scene, StackEnvConfig env, policy::ActionGrid grid, int actors,
                                 std::shared_ptr<const vlm::Detector> detector, RenderConfig render)
    : scene_(scene), env_config_(std::move(env)), grid_(grid), detector_(std::move(detector)),
      render_config_(std::move(render)) {
  if (actors < 1) throw Error("the number of actors must be at least 1, got " + std::to_string(actors));
  if (grid_.half > env_config_.workspace_half + 1e-9) {
    throw Error("the action grid (half side " + std::to_string(grid_.half) + " m) is larger than the workspace (" +
                std::to_string(env_config_.workspace_half) + " m)");
  }
  for (int a = 0; a < actors; ++a) workers_.push_back(std::make_unique<Worker>());
  threads_ = std::make_unique<WorkerThreads>(actors);
}

ThreadCollector::~ThreadCollector() {
  // Each EGL context is freed on the thread where it is current.
  try {
    threads_->Run([&](int a, const std::atomic<bool>&) {
      std::lock_guard<std::mutex> lock(EglMutex());
      workers_[a]->renderer.reset();
    });
  } catch (...) {
    // A destructor must not throw; the contexts die with the process.
  }
}

Episode ThreadCollector::RunEpisode(Worker& w, const policy::PolicyActor& actor, const CollectRequest& request,
                                    int64_t k, CollectStats& stats) {
  Episode e;
  e.index = k;
  e.reset_seed = DeriveSeed(request.stream_seed, static_cast<uint64_t>(k));
  std::mt19937_64 rng(DeriveSeed(e.reset_seed, 1));
  const torch::Tensor goal = torch::from_blob(const_cast<float*>(request.goal.data()),
                                              {static_cast<int64_t>(request.goal.size())}, torch::kFloat32);
  StackEnv& env = *w.env;
  env.set_task(request.task);
  w.views.clear();
  // frame[t]: which rendered frame observation t uses, or kNoFrame for a zero embedding. The reset
  // observation is never rendered: Reset places the cubes apart with nothing held, so no caption
  // holds there, and a sub-goal detected at t = 0 earns no prefix anyway (relabel.h). A pick that
  // grasped nothing leaves every object where it was (only the tool moved), so no caption can have
  // changed and the previous observation's embedding stands for it (see the file comment).
  constexpr int64_t kNoFrame = -1;
  std::vector<int64_t> frame;
  int64_t frames = 0;
  std::vector<RgbImage> rendered;  // this observation's views, when record_images rendered them
  auto observe = [&](bool missed_pick) {
    e.states.push_back(StateVector(env.state()));
    e.truth.push_back(CaptionLabels(env.state(), env_config_.on_top));
    if (request.record_physics) {
      const std::vector<double> p = env.PhysicsState();
      e.physics_size = static_cast<int>(p.size());
      e.physics.insert(e.physics.end(), p.begin(), p.end());
    }
    rendered.clear();
    if (request.record_images) {
      const auto t0 = Clock::now();
      rendered = w.renderer->Render(env.model(), env.data());
      for (const RgbImage& im : rendered) e.images.insert(e.images.end(), im.pixels.begin(), im.pixels.end());
      stats.render_s += SecondsSince(t0);
    }
    if (!request.embed) return;
    if (e.states.size() == 1) {
      frame.push_back(kNoFrame);
      return;
    }
    if (missed_pick) {
      const auto& before = e.states[e.states.size() - 2];
      const auto& after = e.states.back();
      float moved = 0;
      for (int i = 0; i < 9; ++i) moved = std::max(moved, std::abs(after[i] - before[i]));  // object xyz
      if (moved < kUnmovedTolerance) {
        frame.push_back(frames - 1);
        return;
      }
    }
    const auto t0 = Clock::now();
    const auto images = rendered.empty() ? w.renderer->Render(env.model(), env.data()) : rendered;
    for (const RgbImage& im : images) w.views.insert(w.views.end(), im.pixels.begin(), im.pixels.end());
    stats.render_s += SecondsSince(t0);
    frame.push_back(frames++);
  };
  auto t0 = Clock::now();
  env.Reset(e.reset_seed);
  stats.env_s += SecondsSince(t0);
  observe(false);
  while (!env.done()) {
    t0 = Clock::now();
    const int cell = actor.Act(goal, e.states.back(), request.act, rng);
    stats.policy_s += SecondsSince(t0);
    const auto xy = grid_.CenterOf(cell);
    t0 = Clock::now();
    const StepResult r = env.Step(Action{xy[0], xy[1]});
    stats.env_s += SecondsSince(t0);
    ++stats.env_steps;
    e.cells.push_back(cell);
    if (r.solved && e.reward_step == 0) e.reward_step = env.steps();
    observe(r.primitive == Primitive::kPickNothing);
  }
  if (request.embed) {
    t0 = Clock::now();
    const int d = detector_->config().embed_dim;
    e.embed_dim = d;
    e.embeddings.assign(frame.size() * static_cast<size_t>(d), 0.f);
    if (frames > 0) {
      const torch::Tensor views = torch::from_blob(w.views.data(),
                                                   {frames, static_cast<int64_t>(render_config_.cameras.size()),
                                                    render_config_.height, render_config_.width, 3},
                                                   torch::kUInt8);
      const torch::Tensor emb = detector_->Embed(views).contiguous();
      const float* rows = emb.data_ptr<float>();
      for (size_t t = 0; t < frame.size(); ++t) {
        if (frame[t] != kNoFrame) std::memcpy(&e.embeddings[t * d], rows + frame[t] * d, sizeof(float) * d);
      }
    }
    stats.embed_s += SecondsSince(t0);
    stats.frames_embedded += frames;
  }
  return e;
}

std::vector<Episode> ThreadCollector::Collect(const policy::PolicyActor& actor, const CollectRequest& request) {
  if (request.embed && !detector_) throw Error("this collector has no VLM, so it cannot embed observations");
  if (request.episodes < 0) throw Error("a negative number of episodes was requested");
  const auto start = Clock::now();
  std::vector<Episode> episodes(request.episodes);
  std::vector<CollectStats> per_actor(workers_.size());
  std::atomic<int64_t> next{0};
  threads_->Run([&](int a, const std::atomic<bool>& failed) {
    SetActorThreads();  // actors share the cores; no intra-op threads inside an actor
    Worker& w = *workers_[a];
    if (!w.env) w.env = std::make_unique<StackEnv>(scene_, env_config_, request.task);
    if ((request.embed || request.record_images) && !w.renderer) {
      // Created (and made current) on this actor's own thread, where it stays for good.
      std::lock_guard<std::mutex> lock(EglMutex());
      w.renderer = std::make_unique<Renderer>(w.env->model(), render_config_, /*slot=*/a);
    }
    for (int64_t i = next++; i < request.episodes && !failed; i = next++) {
      episodes[i] = RunEpisode(w, actor, request, request.first_episode + i, per_actor[a]);
    }
  });
  stats_ = CollectStats{};
  for (const auto& s : per_actor) stats_ += s;
  stats_.wall_s = SecondsSince(start);
  return episodes;
}

}  // namespace lcagent::agent
