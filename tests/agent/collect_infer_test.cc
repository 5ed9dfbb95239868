#include "agent/collect_infer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "error_of.h"
#include "metrics_curve.h"
#include "temp_dir.h"

namespace lcagent::agent {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;

class CollectInferTest : public ::testing::Test {
 protected:
  static AgentConfig GraspConfig() {
    AgentConfig c;
    c.task = "Grasp the red object";
    c.rewards = RewardSource::kOracle;
    c.seed = 3;
    c.actors = 2;
    c.episodes_per_round = 100;
    c.bc_steps = 40;
    c.eval_episodes = 50;
    c.max_env_steps = 2500;  // 5 rounds: 0.34 before training, 0.74 at round 5 (the budget that shows it)
    return c;
  }

  static std::string ReadAll(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }

  // metrics.csv without the timing columns, which differ between runs.
  static std::vector<std::string> CurveRows(const fs::path& run, const std::vector<std::string>& also_drop = {}) {
    return lcagent::testing::MetricsCurve(run.string(), also_drop);
  }

  const lcagent::testing::TempDir tmp_;
  const fs::path root_ = tmp_.path();
};

TEST_F(CollectInferTest, LearnsToGraspFromOracleSubgoalRewards) {
  auto run = CollectInferRun::Create(GraspConfig(), (root_ / "run").string());
  while (!run->Finished()) run->Step();
  const auto& h = run->history();
  ASSERT_GE(h.size(), 3u);
  EXPECT_EQ(h.front().round, 0);
  EXPECT_EQ(h.front().env_steps, 0);
  EXPECT_GT(h.back().buffer_samples, 0);
  // Measured with this config: 0.34 before training, 0.60-0.74 over rounds 1-5 (0.80 by 4,200 env
  // steps; 50 evaluation episodes: +-0.07 of noise per round).
  double best = 0;
  for (const auto& m : h) best = std::max(best, m.eval_success);
  EXPECT_GE(best, 0.65) << "best greedy grasp success within " << h.back().env_steps << " env steps";
  EXPECT_GT(h.back().eval_success, h.front().eval_success + 0.15);
  EXPECT_DOUBLE_EQ(h.back().reward_precision, 1.0);  // the annotator never lies
  // Files a run leaves.
  for (const char* f : {"config.json", "plan.json", "metrics.csv", "policy.safetensors", "checkpoints/LATEST"}) {
    EXPECT_TRUE(fs::exists(root_ / "run" / f)) << f;
  }
  EXPECT_EQ(CurveRows(root_ / "run").size(), h.size() + 1);
}

TEST_F(CollectInferTest, SameSeedSameCurveAndResumeContinuesIt) {
  AgentConfig c = GraspConfig();
  c.max_env_steps = 1400;  // rounds 0-3: two of them after the resume
  c.eval_episodes = 20;
  {
    auto straight = CollectInferRun::Create(c, (root_ / "straight").string());
    while (!straight->Finished()) straight->Step();
  }
  {
    auto first = CollectInferRun::Create(c, (root_ / "split").string());
    first->Step();
    first->Step();
  }
  auto resumed = CollectInferRun::Resume((root_ / "split").string());
  EXPECT_EQ(resumed->history().size(), 2u);
  while (!resumed->Finished()) resumed->Step();
  EXPECT_EQ(CurveRows(root_ / "straight"), CurveRows(root_ / "split"));
}

// Evaluating after every 2nd round only (and the last) leaves every other column of metrics.csv as
// it is: evaluation feeds nothing back. The rounds between record no success.
TEST_F(CollectInferTest, EvaluatingEveryKthRoundChangesNothingElse) {
  AgentConfig c = GraspConfig();
  c.max_env_steps = 1000;  // rounds 0-2: round 1 is skipped, round 2 is the last
  c.eval_episodes = 10;
  auto every = CollectInferRun::Create(c, (root_ / "every").string());
  while (!every->Finished()) every->Step();
  c.eval_every = 2;
  auto sparse = CollectInferRun::Create(c, (root_ / "sparse").string());
  while (!sparse->Finished()) sparse->Step();
  ASSERT_EQ(every->history().size(), 3u);
  ASSERT_EQ(sparse->history().size(), 3u);
  EXPECT_EQ(sparse->history()[0].eval_success, every->history()[0].eval_success);
  EXPECT_TRUE(std::isnan(sparse->history()[1].eval_success));
  EXPECT_EQ(sparse->history()[1].eval_s, 0);
  EXPECT_EQ(sparse->history()[2].eval_success, every->history()[2].eval_success);
  // The rows without their success column are the same.
  EXPECT_EQ(CurveRows(root_ / "every", {"eval_success"}), CurveRows(root_ / "sparse", {"eval_success"}));
  c.eval_every = 0;
  EXPECT_THAT(ErrorOf([&] { CollectInferRun::Create(c, (root_ / "bad").string()); }), HasSubstr("eval_every"));
}

// Asynchronous BC (the learner trains while the actors collect) depends on no thread timing: the
// same seed gives the same curve, split by a resume or not, and it still learns to grasp.
TEST_F(CollectInferTest, AsyncBcIsDeterministicAndLearns) {
  AgentConfig c = GraspConfig();
  c.async_bc = true;
  c.max_env_steps = 1600;  // rounds 0-3; 0.63 greedy success at round 2
  c.eval_episodes = 30;
  {
    auto straight = CollectInferRun::Create(c, (root_ / "straight").string());
    while (!straight->Finished()) straight->Step();
    double best = 0;
    for (const auto& m : straight->history()) best = std::max(best, m.eval_success);
    EXPECT_GE(best, 0.5);
  }
  {
    auto first = CollectInferRun::Create(c, (root_ / "split").string());
    first->Step();
    first->Step();
  }
  auto resumed = CollectInferRun::Resume((root_ / "split").string());
  while (!resumed->Finished()) resumed->Step();
  EXPECT_EQ(CurveRows(root_ / "straight"), CurveRows(root_ / "split"));
  c.learner_threads = 2;
  EXPECT_THROW(CollectInferRun::Create(c, (root_ / "bad").string()), Error);
}

TEST_F(CollectInferTest, ResumeDropsMetricsRowsOfALostRound) {
  AgentConfig c = GraspConfig();
  c.eval_episodes = 10;
  {
    auto run = CollectInferRun::Create(c, (root_ / "run").string());
    // A row times the checkpoint written after the row before it: none before round 0.
    EXPECT_EQ(run->Step().checkpoint_s, 0.0);
    EXPECT_GT(run->Step().checkpoint_s, 0.0);
  }
  // A run written before the actor-second and store timing columns: its 17 first columns only.
  const fs::path metrics = root_ / "run" / "metrics.csv";
  const std::vector<std::string> before = CurveRows(root_ / "run");
  const std::string whole_header = ReadAll(metrics).substr(0, ReadAll(metrics).find('\n'));
  {
    std::stringstream in(ReadAll(metrics));
    std::string old;
    for (std::string line; std::getline(in, line);) {
      std::stringstream cells(line);
      std::string cell, kept;
      for (int i = 0; i < 17 && std::getline(cells, cell, ','); ++i) kept += (i ? "," : "") + cell;
      old += kept + "\n";
    }
    std::ofstream(metrics) << old;
  }
  // A kill after the row of round 2 was appended but before its checkpoint: fake the row.
  {
    std::ofstream f(metrics, std::ios::app);
    f << "2,1000,200,5,5,1,1,1,0,1,0.5,1,0.1,0.1,0.1,0.1,9\n3,12";
  }
  auto resumed = CollectInferRun::Resume((root_ / "run").string());
  EXPECT_EQ(resumed->history().size(), 2u);
  // Rewritten under the whole header, the old rows' values kept, the columns they lacked NaN.
  EXPECT_EQ(ReadAll(metrics).substr(0, ReadAll(metrics).find('\n')), whole_header);
  EXPECT_EQ(CurveRows(root_ / "run"), before);
  EXPECT_TRUE(std::isnan(resumed->history()[1].store_s));
  const RoundMetrics m = resumed->Step();
  EXPECT_EQ(m.round, 2);
  EXPECT_FALSE(std::isnan(m.store_s));
  EXPECT_TRUE(std::isnan(m.checkpoint_s));  // the last session's checkpoint was not timed
}

// A prefix decay outside (0, 1] or an env share outside [0, 1) is refused before anything is
// written; a run without a checkpoint has nothing for `lcagent eval` to inspect, and a run opened
// for inspection refuses to train.
TEST_F(CollectInferTest, BadDecayNoCheckpointAndReadOnlyAreClearErrors) {
  AgentConfig c = GraspConfig();
  c.prefix_decay = 0.0;
  EXPECT_THAT(ErrorOf([&] { CollectInferRun::Create(c, (root_ / "decay").string()); }), HasSubstr("prefix_decay"));
  EXPECT_FALSE(fs::exists(root_ / "decay"));
  c = GraspConfig();
  c.env_reward_share = 1.0;  // nothing left for the sub-goals, and Sample refuses it
  EXPECT_THAT(ErrorOf([&] { CollectInferRun::Create(c, (root_ / "share").string()); }), HasSubstr("env_reward_share"));
  EXPECT_FALSE(fs::exists(root_ / "share"));
  c = GraspConfig();
  c.eval_episodes = 5;
  CollectInferRun::Create(c, (root_ / "fresh").string());  // config.json, no checkpoint yet
  EXPECT_THAT(ErrorOf([&] { CollectInferRun::Open((root_ / "fresh").string()); }), HasSubstr("no checkpoint"));
  CollectInferRun::Resume((root_ / "fresh").string())->Step();  // round 0: a checkpoint
  auto opened = CollectInferRun::Open((root_ / "fresh").string());
  EXPECT_THAT(ErrorOf([&] { opened->Step(); }), HasSubstr("read-only"));
}

TEST_F(CollectInferTest, RefusesAnExistingRunDirectoryWithoutTouchingIt) {
  fs::create_directories(root_ / "run");
  std::ofstream(root_ / "run" / "notes.txt") << "keep me";
  EXPECT_THAT(ErrorOf([&] { CollectInferRun::Create(GraspConfig(), (root_ / "run").string()); }), HasSubstr("--resume"));
  EXPECT_EQ(ReadAll(root_ / "run" / "notes.txt"), "keep me");
}

TEST_F(CollectInferTest, RefusedTaskAndMismatchedVlmLeaveNoDirectory) {
  AgentConfig c = GraspConfig();
  c.task = "Juggle the red object";
  EXPECT_THROW(CollectInferRun::Create(c, (root_ / "a").string()), Error);
  EXPECT_FALSE(fs::exists(root_ / "a"));
  c = GraspConfig();
  c.vlm_dir = (root_ / "no_such_vlm").string();
  EXPECT_THAT(ErrorOf([&] { CollectInferRun::Create(c, (root_ / "b").string()); }), HasSubstr("--vlm"));
  EXPECT_FALSE(fs::exists(root_ / "b"));
  c = GraspConfig();
  c.policy.goal_dim = 64;  // the VLM embeds into 128
  EXPECT_THROW(CollectInferRun::Create(c, (root_ / "c").string()), Error);
}

TEST_F(CollectInferTest, ResumeOfSomethingElseIsAClearError) {
  EXPECT_THROW(CollectInferRun::Resume((root_ / "nothing").string()), Error);
  fs::create_directories(root_ / "bad");
  std::ofstream(root_ / "bad" / "config.json") << "{\"task\": \"Grasp the red object\", \"colour\": 1}";
  EXPECT_THAT(ErrorOf([&] { CollectInferRun::Resume((root_ / "bad").string()); }), HasSubstr("colour"));
}

TEST(AgentConfigJson, RoundTripsAndRejectsUnknownKeys) {
  AgentConfig c;
  c.task = "Stack all three objects";
  c.rewards = RewardSource::kEnv;
  c.seed = 77;
  c.act.epsilon = 0.25;
  c.env.horizon = 12;
  c.plan_order = true;
  c.bc.shards = 3;
  const AgentConfig back = AgentConfigFromJson(AgentConfigToJson(c), "test");
  EXPECT_EQ(AgentConfigToJson(back), AgentConfigToJson(c));
  EXPECT_TRUE(back.plan_order);
  EXPECT_EQ(back.bc.shards, 3);
  auto j = AgentConfigToJson(c);
  j["env"]["horizn"] = 3;
  EXPECT_THROW(AgentConfigFromJson(j, "test"), Error);
}

}  // namespace
}  // namespace lcagent::agent
