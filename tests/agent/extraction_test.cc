#include "agent/extraction.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "agent/collect_infer.h"
#include "agent/curriculum.h"
#include "core/error.h"
#include "error_of.h"
#include "temp_dir.h"
#include "vlm/detector.h"

namespace lcagent::agent {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;

class ExtractionTest : public ::testing::Test {
 protected:
  // A scripted episode (pick `a`, place it on `b`, then pick `c` from the floor) with physics states.
  static Episode Scripted(StackEnv& env, uint64_t seed, Color a, Color b, Color c, const policy::ActionGrid& grid) {
    Episode e;
    e.reset_seed = seed;
    env.Reset(seed);
    auto observe = [&] {
      e.states.push_back(StateVector(env.state()));
      e.truth.push_back(CaptionLabels(env.state(), env.config().on_top));
      const auto p = env.PhysicsState();
      e.physics.insert(e.physics.end(), p.begin(), p.end());
      e.physics_size = int(p.size());
    };
    observe();
    for (Color target : {a, b, c}) {
      const auto& pos = env.state().object(target).pos;
      const int cell = grid.CellOf(pos[0], pos[1]);
      const auto xy = grid.CenterOf(cell);
      env.Step({xy[0], xy[1]});
      e.cells.push_back(cell);
      observe();
      if (env.done()) break;
    }
    return e;
  }

  const lcagent::testing::TempDir tmp_;
  const fs::path root_ = tmp_.path();
};

TEST_F(ExtractionTest, StoredEpisodesConvertBothWaysOnTheGrid) {
  const policy::ActionGrid grid{32, 0.17};
  StackEnv env({}, TripleStackTask());
  const Episode e = Scripted(env, 4, Color::kRed, Color::kBlue, Color::kGreen, grid);
  ASSERT_EQ(e.actions(), 3);
  const store::StoredEpisode s = ToStoredEpisode(e, "Stack all three objects", "run-x", grid);
  EXPECT_EQ(s.actions.size(), 3u);
  EXPECT_EQ(s.obs_state.size(), 4u);
  const Episode back = FromStoredEpisode(s, grid);
  EXPECT_EQ(back.cells, e.cells);
  EXPECT_EQ(back.states, e.states);
  EXPECT_EQ(back.truth, e.truth);
  EXPECT_EQ(back.physics, e.physics);
  EXPECT_EQ(back.physics_size, e.physics_size);
  Episode no_physics = e;
  no_physics.physics.clear();
  EXPECT_THAT(ErrorOf([&] { ToStoredEpisode(no_physics, "t", "r", grid); }), HasSubstr("record_physics"));
}

// The env's own predicate, read from the stored physics states, for tasks the episode was not
// collected for.
TEST_F(ExtractionTest, SolvedStepIsTheFirstStoredStateWhereTheTaskHolds) {
  const policy::ActionGrid grid{32, 0.17};
  StackEnv env({}, TripleStackTask());
  const Episode e = Scripted(env, 4, Color::kRed, Color::kBlue, Color::kGreen, grid);
  StackEnv reader({}, TripleStackTask());
  EXPECT_EQ(SolvedStep(e, GraspTask(Color::kRed), reader), 1);
  EXPECT_EQ(SolvedStep(e, StackTask(Color::kRed, Color::kBlue), reader), 2);
  EXPECT_EQ(SolvedStep(e, GraspTask(Color::kGreen), reader), 3);
  EXPECT_EQ(SolvedStep(e, StackTask(Color::kBlue, Color::kRed), reader), 0);
  EXPECT_EQ(SolvedStep(e, TripleStackTask(), reader), 0);
}

// One code path: a run's own round, extracted again from the store for the same task, gives the
// same prefixes as the online Infer phase gave (VLM rewards from the cache the run wrote).
TEST_F(ExtractionTest, ExtractingARunsOwnRoundReproducesItsOnlinePrefixes) {
  AgentConfig c;
  c.task = "Stack the red object on the blue object";
  c.rewards = RewardSource::kVlm;
  c.seed = 5;
  c.episodes_per_round = 40;
  c.eval_episodes = 10;
  c.bc_steps = 4;
  c.max_env_steps = 1;  // one round
  c.store = (root_ / "store").string();
  auto run = CollectInferRun::Create(c, (root_ / "run").string());
  run->Step();                                 // round 0
  const RoundMetrics m = run->Step();          // round 1: collected, relabelled, stored
  const int64_t online_prefixes = m.buffer_prefixes, online_samples = m.buffer_samples;
  ASSERT_GT(online_prefixes, 0) << "the round should find some sub-goal (grasps at least)";
  const SubgoalSet subgoals = run->subgoals();  // the plan and text embeddings the run used
  run.reset();  // releases the store's lock

  StackEnv env({}, ParseTask(c.task));
  auto st = store::LifelongStore::OpenForAppend(c.store, StoreMetaFor(c.env, RenderConfig{}, env.PhysicsStateSize(), false));
  ASSERT_EQ(st.Shards().size(), 1u);
  EXPECT_EQ(st.Shards()[0].demos, 40);
  EXPECT_FALSE(st.Shards()[0].embedding_sha256.empty());
  const vlm::Detector detector = vlm::Detector::Load(ResolvedVlmDir(c));
  ExtractionContext ctx;
  ctx.detector = &detector;
  ctx.vlm_sha256 = st.Shards()[0].embedding_sha256;
  ctx.env = &env;
  int64_t prefixes = 0, samples = 0;
  const ExtractionStats stats = ExtractFromStore(st, ParseTask(c.task), subgoals, {RewardSource::kVlm, false}, ctx,
                                                 [&](const std::vector<Episode>&, const InferOutcome& o) {
                                                   prefixes += int64_t(o.prefixes.size());
                                                   for (const auto& p : o.prefixes) samples += p.length;
                                                 });
  EXPECT_EQ(stats.from_cache, stats.observations);
  EXPECT_EQ(stats.episodes, 40);
  EXPECT_EQ(prefixes, online_prefixes);
  EXPECT_EQ(samples, online_samples);
}

// A cache made by other VLM weights is never trusted: the observations are re-rendered from the
// stored physics states (no images stored), re-embedded, and cached back as a sidecar that the
// next extraction with those weights reads.
TEST_F(ExtractionTest, ACacheOfOtherWeightsIsReRenderedAndCachedBack) {
  AgentConfig c;
  c.task = "Grasp the red object";
  c.rewards = RewardSource::kVlm;
  c.seed = 2;
  c.episodes_per_round = 12;
  c.eval_episodes = 5;
  c.bc_steps = 2;
  c.max_env_steps = 1;
  c.store = (root_ / "store").string();
  auto run = CollectInferRun::Create(c, (root_ / "run").string());
  while (!run->Finished()) run->Step();
  const SubgoalSet subgoals = run->subgoals();
  run.reset();
  StackEnv env({}, ParseTask(c.task));
  auto st = store::LifelongStore::OpenForAppend(c.store, StoreMetaFor(c.env, RenderConfig{}, env.PhysicsStateSize(), false));
  const vlm::Detector detector = vlm::Detector::Load(ResolvedVlmDir(c));
  ExtractionContext ctx;
  ctx.detector = &detector;
  ctx.vlm_sha256 = std::string(64, 'a');  // "other weights"
  ctx.env = &env;
  ctx.write_cache = true;
  auto none = [](const std::vector<Episode>&, const InferOutcome&) {};
  const ExtractionStats first = ExtractFromStore(st, ParseTask(c.task), subgoals, {RewardSource::kVlm, false}, ctx, none);
  EXPECT_EQ(first.from_cache, 0);
  EXPECT_EQ(first.re_rendered, first.observations);
  EXPECT_GT(first.observations, 12);
  const ExtractionStats second = ExtractFromStore(st, ParseTask(c.task), subgoals, {RewardSource::kVlm, false}, ctx, none);
  EXPECT_EQ(second.from_cache, second.observations);
  EXPECT_EQ(second.env_rewards, first.env_rewards);
  EXPECT_EQ(second.subgoal_rewards, first.subgoal_rewards);
}

// Sequential tasks over one store: the second task starts from what the first stored (reuse on),
// or from nothing (reuse off); a re-run of the same command continues instead of starting over,
// and a different curriculum in the same directory is refused.
TEST_F(ExtractionTest, ACurriculumReusesTheStoreOnlyWhenAsked) {
  CurriculumSpec spec;
  spec.tasks = {"Grasp the red object", "Grasp the blue object"};
  spec.base.rewards = RewardSource::kOracle;
  spec.base.seed = 1;
  spec.base.episodes_per_round = 30;
  spec.base.eval_episodes = 10;
  spec.base.bc_steps = 4;
  spec.base.reuse_bc_steps = 20;
  spec.base.max_env_steps = 200;
  for (bool reuse : {true, false}) {
    spec.reuse = reuse;
    spec.store = (root_ / (reuse ? "store_on" : "store_off")).string();
    spec.out = (root_ / (reuse ? "on" : "off")).string();
    int rounds = 0;
    const auto results = RunCurriculum(spec, [&](int, const std::string&, const RoundMetrics&) { ++rounds; });
    ASSERT_EQ(results.size(), 2u);
    EXPECT_GT(rounds, 2);
    EXPECT_TRUE(results[0].extraction.is_null()) << "nothing stored before the first task";
    if (reuse) {
      ASSERT_TRUE(results[1].extraction.is_object());
      EXPECT_GT(results[1].extraction["episodes"].get<int64_t>(), 0);
      EXPECT_GT(results[1].extraction["samples"].get<int64_t>(), 0) << "the first task's exploration grasped blue sometimes";
    } else {
      EXPECT_TRUE(results[1].extraction.is_null());
    }
    EXPECT_TRUE(fs::exists(fs::path(spec.out) / "summary.json"));
    // Again: everything is finished, nothing new is collected.
    rounds = 0;
    RunCurriculum(spec, [&](int, const std::string&, const RoundMetrics&) { ++rounds; });
    EXPECT_EQ(rounds, 0);
  }
  CurriculumSpec other = spec;
  other.tasks = {"Grasp the green object"};
  EXPECT_THAT(ErrorOf([&] { RunCurriculum(other, nullptr); }), HasSubstr("the tasks"));
  EXPECT_THAT(ErrorOf([] { SplitTasks("Grasp the red object;;Grasp the blue object"); }), HasSubstr("empty item"));
  EXPECT_EQ(SplitTasks(" Grasp the red object ; Stack all three objects ").size(), 2u);
  EXPECT_EQ(TaskSlug("Stack the red object on the blue object"), "stack_red_on_blue");
}

// A store made for another env config (here another horizon) is refused by a run, naming the field.
TEST_F(ExtractionTest, AStoreOfAnotherEnvConfigIsRefused) {
  AgentConfig c;
  c.task = "Grasp the red object";
  c.rewards = RewardSource::kEnv;
  c.episodes_per_round = 5;
  c.eval_episodes = 2;
  c.max_env_steps = 1;
  c.store = (root_ / "store").string();
  {
    auto run = CollectInferRun::Create(c, (root_ / "a").string());
    while (!run->Finished()) run->Step();
  }
  c.env.horizon = 7;
  EXPECT_THAT(ErrorOf([&] { CollectInferRun::Create(c, (root_ / "b").string()); }), HasSubstr("horizon"));
  EXPECT_FALSE(fs::exists(root_ / "b")) << "a refused run leaves no directory";
}

}  // namespace
}  // namespace lcagent::agent
