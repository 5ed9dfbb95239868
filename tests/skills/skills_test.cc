// The skill table, hindsight relabeling of every reward, the scheduler's resume point, and skill
// runs end to end (small budgets): hindsight, resume, and scheduled episodes' invariants.
#include "skills/skills.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "agent/infer_rewards.h"
#include "skills/scheduler.h"
#include "skills/skill_run.h"
#include "core/error.h"
#include "env/annotator.h"
#include "error_of.h"
#include "metrics_curve.h"
#include "temp_dir.h"

namespace lcagent::skills {
namespace {

using namespace lcagent::agent;  // the layer below

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;

TEST(SkillTable, EachSkillsTaskIsSolvedExactlyWhenItsCaptionHolds) {
  // Red held, green on blue: the predicate of every skill's task agrees with its caption.
  WorldState s;
  s.object(Color::kBlue).pos = {0.05, 0.0, 0.025};
  s.object(Color::kGreen).pos = {0.05, 0.0, 0.075};
  SetTouching(s, Color::kGreen, Color::kBlue);
  s.object(Color::kBlue).touches_basket = true;
  s.object(Color::kRed).pos = {-0.05, 0.0, 0.14};
  s.object(Color::kRed).touches_tool = true;
  s.held = ColorIndex(Color::kRed);
  int holding = 0;
  for (const Caption& c : AllCaptions()) {
    EXPECT_EQ(TaskSolved(SkillTask(c), s), CaptionHolds(s, c)) << CaptionText(c);
    holding += CaptionHolds(s, c);
  }
  EXPECT_EQ(holding, 2);  // grasping red, green on blue
  EXPECT_EQ(SkillTask(GraspingCaption(Color::kGreen)), GraspTask(Color::kGreen));
  EXPECT_EQ(SkillTask(OnTopCaption(Color::kRed, Color::kBlue)), StackTask(Color::kRed, Color::kBlue));
  EXPECT_EQ(SkillSlug(OnTopCaption(Color::kRed, Color::kBlue)), "red_on_blue");
  EXPECT_EQ(SkillSlug(GraspingCaption(Color::kBlue)), "grasp_blue");
}

TEST(SkillTable, ParsesAllOrAListAndNamesWhatIsWrong) {
  EXPECT_EQ(ParseSkillList("all").size(), 9u);
  const auto two = ParseSkillList(" The robot is grasping the red object; The red object is on top of the blue object ;");
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[1], OnTopCaption(Color::kRed, Color::kBlue));
  EXPECT_THAT(ErrorOf([] { ParseSkillList("The robot is juggling the red object"); }), HasSubstr("juggling"));
  EXPECT_THAT(ErrorOf([] { ParseSkillList("The robot is grasping the red object;the robot is grasping the red object"); }),
              HasSubstr("listed twice"));
  EXPECT_THAT(ErrorOf([] { ParseSkillList(" ; "); }), HasSubstr("no skills"));
}

TEST(SkillTable, ConfigRoundTripsAndRejectsUnknownKeys) {
  SkillsConfig c = DefaultSkillsConfig();
  c.skills = "The robot is grasping the red object";
  c.agent.seed = 17;
  c.agent.env.horizon = 7;
  const SkillsConfig back = SkillsConfigFromJson(SkillsConfigToJson(c), "test");
  EXPECT_EQ(back.skills, c.skills);
  EXPECT_EQ(back.agent.seed, 17u);
  EXPECT_EQ(back.agent.env.horizon, 7);
  nlohmann::json j = SkillsConfigToJson(c);
  j["skillz"] = 1;
  EXPECT_THAT(ErrorOf([&] { SkillsConfigFromJson(j, "cfg.json"); }), HasSubstr("skillz"));
  j = SkillsConfigToJson(c);
  j["skills"] = "The robot is grasping the purple object";
  EXPECT_THAT(ErrorOf([&] { SkillsConfigFromJson(j, "cfg.json"); }), HasSubstr("cfg.json"));
}

// Two captions first detected at the same observation: one prefix with every_reward off (the
// task runs), one per caption with it on (the skills' hindsight relabeling).
TEST(HindsightRelabeling, EveryRewardKeepsEachCaptionsPrefix) {
  Episode e;
  e.states.resize(4);
  e.truth.resize(4);
  e.cells = {1, 2, 3};
  const Caption a = OnTopCaption(Color::kRed, Color::kBlue), b = OnTopCaption(Color::kGreen, Color::kRed);
  for (int t = 2; t < 4; ++t) {
    e.truth[t][CaptionIndex(a)] = true;
    e.truth[t][CaptionIndex(b)] = true;
  }
  SubgoalSet set;
  set.captions = {a, b};
  const InferOutcome one = InferRewards({e}, set, {RewardSource::kOracle, false, false});
  const InferOutcome each = InferRewards({e}, set, {RewardSource::kOracle, false, true});
  ASSERT_EQ(one.prefixes.size(), 1u);
  ASSERT_EQ(each.prefixes.size(), 2u);
  EXPECT_EQ(each.prefixes[0].length, 2);
  EXPECT_EQ(each.prefixes[0].source, 1);
  EXPECT_EQ(each.prefixes[1].length, 2);
  EXPECT_EQ(each.prefixes[1].source, 2);
  EXPECT_EQ(each.subgoal_rewards, 2);
}

TEST(ResumePoint, FirstMissingEffectWithGraspsDoneByTheirPlacement) {
  const std::vector<Caption> triple = {GraspingCaption(Color::kRed), OnTopCaption(Color::kRed, Color::kBlue),
                                       GraspingCaption(Color::kGreen), OnTopCaption(Color::kGreen, Color::kRed)};
  EXPECT_EQ(ResumePoint(triple, {false, false, false, false}), 0);
  EXPECT_EQ(ResumePoint(triple, {true, false, false, false}), 1);   // red held: place it
  EXPECT_EQ(ResumePoint(triple, {false, true, false, false}), 2);   // red on blue: grasp green
  EXPECT_EQ(ResumePoint(triple, {false, true, true, false}), 3);    // green held: place it
  EXPECT_EQ(ResumePoint(triple, {false, true, false, true}), 4);    // done
  EXPECT_EQ(ResumePoint(triple, {false, false, true, false}), 0);   // the tower fell, green in hand: start over
  EXPECT_EQ(ResumePoint(triple, {false, false, false, true}), 0);   // green on red but red fell off blue
  EXPECT_THAT(ErrorOf([&] { ResumePoint(triple, {true}); }), HasSubstr("one truth per plan caption"));
}

class SkillRunTest : public ::testing::Test {
 protected:
  static SkillsConfig Small(RewardSource rewards) {
    SkillsConfig c = DefaultSkillsConfig();
    c.agent.rewards = rewards;
    c.agent.seed = 5;
    c.agent.actors = 2;
    c.agent.episodes_per_round = 40;
    c.agent.bc_steps = 8;
    c.agent.eval_episodes = 2;
    c.agent.max_env_steps = 100000;
    return c;
  }

  static std::vector<std::string> Rows(const fs::path& dir) {
    return lcagent::testing::MetricsCurve(dir.string(), {"bc_loss"});  // without bc_loss and the timings
  }

  const lcagent::testing::TempDir tmp_;
  const fs::path root_ = tmp_.path();
};

// Round 1 collects the same episodes (untrained policy, same seeds) either way; relabeled with
// every caption the annotator sees, they give more prefixes than each episode's own skill alone.
TEST_F(SkillRunTest, HindsightRelabelsCaptionsOtherThanTheEpisodesOwnSkill) {
  auto own = SkillRun::Create(Small(RewardSource::kEnv), (root_ / "env").string());
  auto all = SkillRun::Create(Small(RewardSource::kOracle), (root_ / "oracle").string());
  own->Step();
  all->Step();
  const RoundMetrics a = own->Step(), b = all->Step();
  EXPECT_EQ(a.env_steps, b.env_steps);
  EXPECT_EQ(a.env_rewards, b.env_rewards);
  EXPECT_EQ(a.buffer_prefixes, a.env_rewards);  // env rewards only: one prefix per solved episode
  EXPECT_GT(b.buffer_prefixes, a.buffer_prefixes + 10);
  EXPECT_EQ(b.reward_precision, 1.0);  // the annotator is the truth
  ASSERT_EQ(b.success.size(), 9u);
}

TEST_F(SkillRunTest, ResumedRunContinuesTheSameCurveAndRefusesToOverwrite) {
  const SkillsConfig c = Small(RewardSource::kOracle);
  {
    auto run = SkillRun::Create(c, (root_ / "straight").string());
    for (int r = 0; r < 3; ++r) run->Step();
  }
  {
    auto run = SkillRun::Create(c, (root_ / "resumed").string());
    run->Step();
    run->Step();
  }
  auto resumed = SkillRun::Resume((root_ / "resumed").string());
  EXPECT_EQ(resumed->history().size(), 2u);
  resumed->Step();
  EXPECT_EQ(Rows(root_ / "straight"), Rows(root_ / "resumed"));
  EXPECT_THAT(ErrorOf([&] { SkillRun::Create(c, (root_ / "resumed").string()); }), HasSubstr("--resume"));
  EXPECT_THAT(ErrorOf([&] { SkillRun::Resume((root_ / "nothing").string()); }), HasSubstr("not a skills directory"));
}

// Scheduled episodes of an (almost untrained) skill set keep the scheduler's contract whatever the
// policy does: the budget, the plan order of open-loop, the retry bound, and solved = the predicate.
TEST_F(SkillRunTest, ScheduledEpisodesKeepTheSchedulersContract) {
  {
    auto run = SkillRun::Create(Small(RewardSource::kOracle), (root_ / "skills").string());
    run->Step();
    run->Step();
  }
  const SkillLibrary lib = LoadSkillLibrary((root_ / "skills").string());
  const Task task = TripleStackTask();
  const std::vector<Caption> plan = DecomposeTask(task);
  for (bool recover : {false, true}) {
    SchedulerConfig cfg;
    cfg.recover = recover;
    cfg.skill_step_limit = 3;
    cfg.max_retries = 2;
    Scheduler scheduler(lib, cfg);
    const CommandRun run = ScheduleCommand(scheduler, "Stack all three objects", task, plan, 11, 0, 8);
    ASSERT_EQ(run.episodes.size(), 8u);
    int failed = 0;
    for (const ScheduledEpisode& e : run.episodes) {
      const int budget = 3 * (4 + (recover ? 2 : 0));
      EXPECT_LE(static_cast<int>(e.steps.size()), budget);
      EXPECT_EQ(e.solved, e.end == ScheduleEnd::kSolved);
      if (!e.solved) {
        ++failed;
        EXPECT_FALSE(e.FailureKind().empty());
      }
      if (e.solved) {
        EXPECT_EQ(e.failure, ScheduleEvent::kNone);
      }
      int last = 0;
      for (const ScheduledStep& s : e.steps) {
        ASSERT_EQ(s.scores.size(), plan.size());
        ASSERT_EQ(s.truth.size(), plan.size());
        if (!recover) {
          EXPECT_GE(s.subgoal, last);  // open-loop never goes back
        }
        last = s.subgoal;
      }
      if (recover) {
        EXPECT_LE(e.retries, cfg.max_retries + 1);
      } else {
        EXPECT_EQ(e.retries, 0);
      }
    }
    EXPECT_EQ(static_cast<int>(run.failures().size() > 0), failed > 0 ? 1 : 0);
    // The same seed gives the same episodes.
    const CommandRun again = ScheduleCommand(scheduler, "Stack all three objects", task, plan, 11, 0, 8);
    EXPECT_EQ(again.ToJson(true).dump(), run.ToJson(true).dump());
  }
}

TEST_F(SkillRunTest, TheSchedulerNamesSkillsNeverLearnedBeforeActing) {
  SkillsConfig c = Small(RewardSource::kOracle);
  c.skills = "The robot is grasping the red object";
  {
    auto run = SkillRun::Create(c, (root_ / "one").string());
    run->Step();
  }
  const SkillLibrary lib = LoadSkillLibrary((root_ / "one").string());
  Scheduler scheduler(lib, {});
  const std::vector<Caption> plan = DecomposeTask(StackTask(Color::kRed, Color::kBlue));
  ASSERT_EQ(MissingSkills(lib, plan).size(), 1u);
  EXPECT_THAT(ErrorOf([&] { scheduler.CheckPlan(plan); }),
              HasSubstr("never learned: 'The red object is on top of the blue object'"));
}

}  // namespace
}  // namespace lcagent::skills
