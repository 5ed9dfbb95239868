// Collect: actors run episodes with a frozen policy and return them to the learner.
//
//   learner ──(PolicyActor snapshot, CollectRequest)──► EpisodeCollector
//                                                         │ episode indices k = first .. first+n-1
//                         ┌───────────────┬───────────────┤ (an atomic counter hands them out)
//                      actor 0         actor 1   ...   actor A-1   each owns a StackEnv (own
//                      env, renderer   env, renderer              model copy), a Renderer, RNGs
//                         └───────────────┴───────────────┤
//   learner ◄──────── episodes, in index order ───────────┘
//
// Episode k resets with DeriveSeed(request.stream_seed, k) and samples its actions from an RNG
// seeded with DeriveSeed(reset seed, 1), so what an episode does depends only on the policy
// snapshot and k, never on the number of actors or on thread timing. With `embed` set, each
// actor renders o_1..o_T and embeds them with the (thread-safe) VLM as soon as the episode ends,
// except after a pick that grasped nothing and moved no object by kUnmovedTolerance: only the tool
// moved, no caption can have changed, and the previous observation's embedding is reused (most
// steps of an untrained policy are such misses, and rendering and embedding dominate actor time:
// README, `bench train`).
// o_0 gets a zero embedding (cosine 0 with every sub-goal): no caption holds at reset (the cubes
// start apart, nothing held; tests/env/annotator_test.cc), and a detection at t = 0 would earn no
// prefix anyway.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <vector>

#include "agent/agent_config.h"

#include "agent/episode.h"
#include "core/parallel.h"
#include "core/task.h"
#include "env/renderer.h"
#include "env/stack_env.h"
#include "policy/action_grid.h"
#include "policy/policy_config.h"

namespace lcagent::vlm {
class Detector;
}

namespace lcagent::policy {
class PolicyActor;
}

namespace lcagent::agent {

// Largest object displacement (m, any axis) of a missed pick that still counts as "nothing moved".
inline constexpr float kUnmovedTolerance = 1e-3f;

// One batch of episodes to run.
struct CollectRequest {
  Task task;                    // decides the env reward and when an episode ends
  std::vector<float> goal;      // the policy's goal embedding
  policy::ActConfig act;        // sampling (exploration) or greedy (evaluation)
  uint64_t stream_seed = 0;     // episode k resets with DeriveSeed(stream_seed, k)
  int64_t first_episode = 0;    // index of the first episode
  int episodes = 0;             // how many
  bool embed = false;           // render and embed the observations (VLM rewards)
  bool record_physics = false;  // keep every observation's StackEnv::PhysicsState (Episode::physics)
  bool record_images = false;   // render every observation and keep the pixels (Episode::images); the
                                // embeddings still follow the reuse rule above, so curves do not change
};

// Where the time of a collection went (seconds summed over actors, plus the wall clock).
struct CollectStats {
  int64_t env_steps = 0;
  double wall_s = 0;
  double env_s = 0;      // StackEnv::Reset/Step
  double policy_s = 0;   // PolicyActor::Act
  double render_s = 0;   // Renderer::Render
  double embed_s = 0;    // Detector::Embed of the rendered views
  int64_t frames_embedded = 0;  // observations rendered and embedded (the rest reused the previous one)
  CollectStats& operator+=(const CollectStats& o);
};

// Runs episodes somewhere (threads here, MPI ranks elsewhere).
class EpisodeCollector {
 public:
  virtual ~EpisodeCollector() = default;
  // The requested episodes, in index order.
  virtual std::vector<Episode> Collect(const policy::PolicyActor& actor, const CollectRequest& request) = 0;
  // Time accounting of the last Collect.
  virtual const CollectStats& last_stats() const = 0;
};

// Actor threads on this machine.
class ThreadCollector : public EpisodeCollector {
 public:
  // `scene` is copied per actor; `detector` may be null when no request embeds.
  ThreadCollector(const mjModel* scene, StackEnvConfig env, policy::ActionGrid grid, int actors,
                  std::shared_ptr<const vlm::Detector> detector, RenderConfig render = {});
  ~ThreadCollector() override;

  std::vector<Episode> Collect(const policy::PolicyActor& actor, const CollectRequest& request) override;
  const CollectStats& last_stats() const override { return stats_; }
  // Actor threads.
  int actors() const { return static_cast<int>(workers_.size()); }

 private:
  struct Worker;
  Episode RunEpisode(Worker& w, const policy::PolicyActor& actor, const CollectRequest& request, int64_t k,
                     CollectStats& stats);

  const mjModel* scene_;
  StackEnvConfig env_config_;
  policy::ActionGrid grid_;
  std::shared_ptr<const vlm::Detector> detector_;
  RenderConfig render_config_;
  std::vector<std::unique_ptr<Worker>> workers_;
  // Actor a always runs on thread a: its EGL context is created there and never changes threads.
  std::unique_ptr<WorkerThreads> threads_;
  CollectStats stats_;
};

// Builds the collector of a run; the default is a ThreadCollector with config.actors threads
// (MpiCollectorFactory: actor ranks).
using CollectorFactory = std::function<std::unique_ptr<EpisodeCollector>(
    const mjModel* scene, const AgentConfig& config, std::shared_ptr<const vlm::Detector> detector)>;

}  // namespace lcagent::agent
