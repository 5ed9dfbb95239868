#include "agent/collector.h"

#include <cmath>
#include <memory>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "agent/behaviour.h"
#include "core/assets.h"
#include "core/task.h"
#include "policy/policy_actor.h"
#include "vlm/detector.h"

namespace lcagent::agent {
namespace {

// The reset observation holds no caption and gets a zero embedding (never rendered); a missed pick
// moves only the tool, so its observation reuses the previous embedding (not rendered, not
// embedded); every other observation is embedded afresh.
TEST(ThreadCollector, ResetAndMissedPicksAreNotEmbedded) {
  const StackEnvConfig env_config;
  const Task task = ParseTask("Stack the red object on the blue object");
  StackEnv prototype(env_config, task);
  auto detector = std::make_shared<const vlm::Detector>(vlm::Detector::Load(AssetPath("models/vlm")));
  const policy::ActionGrid grid{32, env_config.workspace_half};
  ThreadCollector collector(prototype.model(), env_config, grid, 1, detector);
  policy::PolicyConfig pc;
  const policy::PolicyActor actor(policy::MakePolicyNet(pc, 1));
  CollectRequest req;
  req.task = task;
  req.goal.assign(pc.goal_dim, 0.f);
  req.goal[0] = 1.f;
  req.act.epsilon = 1.0;  // uniform: mostly misses, some grasps
  req.stream_seed = 11;
  req.episodes = 6;
  req.embed = true;
  const auto episodes = collector.Collect(actor, req);
  int64_t observations = 0, reused = 0, changed = 0;
  for (const Episode& e : episodes) {
    const int d = e.embed_dim;
    ASSERT_EQ(d, 128);
    ASSERT_EQ(static_cast<int64_t>(e.embeddings.size()), static_cast<int64_t>(e.states.size()) * d);
    observations += static_cast<int64_t>(e.states.size());
    for (int i = 0; i < d; ++i) ASSERT_EQ(e.embeddings[i], 0.f) << "episode " << e.index;
    for (bool holds : e.truth[0]) EXPECT_FALSE(holds) << "episode " << e.index << ": a caption holds at reset";
    for (size_t t = 1; t < e.states.size(); ++t) {
      const float* prev = e.embeddings.data() + (t - 1) * d;
      const float* cur = e.embeddings.data() + t * d;
      bool same = true;
      for (int i = 0; i < d; ++i) same = same && prev[i] == cur[i];
      if (ClassifyStep(e.states[t - 1], e.states[t]).kind == StepKind::kPickNothing) {
        EXPECT_TRUE(same) << "episode " << e.index << " observation " << t;
        ++reused;
      } else {
        EXPECT_FALSE(same) << "episode " << e.index << " observation " << t;  // a grasp or a place changes the image
        ++changed;
      }
    }
  }
  EXPECT_GT(reused, 0);
  EXPECT_GT(changed, 0);
  EXPECT_EQ(collector.last_stats().frames_embedded, observations - reused - static_cast<int64_t>(episodes.size()));
}

}  // namespace
}  // namespace lcagent::agent
