#include "agent/round_metrics.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "error_of.h"

namespace lcagent::agent {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::ErrorOf;

// The columns of the files that runs wrote before the loop was shared: a run directory from then
// still resumes, and the scripts read the same names.
TEST(RoundMetricsTest, TheHeadersOfTaskAndSkillRuns) {
  EXPECT_EQ(MetricsCsvHeader(),
            "round,env_steps,episodes,buffer_samples,buffer_prefixes,env_rewards,subgoal_rewards,"
            "subgoal_rewards_true,subgoal_missed,reward_precision,eval_success,bc_loss,collect_s,infer_s,bc_s,"
            "eval_s,wall_s,collect_env_s,collect_render_s,collect_embed_s,collect_policy_s,store_s,checkpoint_s");
  EXPECT_EQ(MetricsCsvHeader({{"grasp_red", "red_on_blue"}}),
            "round,env_steps,episodes,buffer_samples,buffer_prefixes,env_rewards,subgoal_rewards,"
            "subgoal_rewards_true,reward_precision,mean_success,min_success,success_grasp_red,success_red_on_blue,"
            "bc_loss,collect_s,infer_s,bc_s,eval_s,wall_s,collect_env_s,collect_render_s,collect_embed_s,"
            "collect_policy_s,store_s,checkpoint_s");
}

// A metrics.csv written before the actor-second and store columns still reads (NaN there); one
// without a column that was always there does not.
TEST(RoundMetricsTest, RowsOfAnOlderHeaderReadWithoutTheNewerColumns) {
  const std::string old_header =
      "round,env_steps,episodes,buffer_samples,buffer_prefixes,env_rewards,subgoal_rewards,"
      "subgoal_rewards_true,subgoal_missed,reward_precision,eval_success,bc_loss,collect_s,infer_s,bc_s,"
      "eval_s,wall_s";
  EXPECT_TRUE(MetricsHeaderReadable(old_header, {}));
  EXPECT_TRUE(MetricsHeaderReadable(MetricsCsvHeader(), {}));
  EXPECT_FALSE(MetricsHeaderReadable("round,env_steps", {}));
  EXPECT_FALSE(MetricsHeaderReadable(old_header.substr(0, old_header.rfind(",wall_s")), {}));
  const RoundMetrics m = ParseMetricsRow(old_header, "3,1500,300,40,9,2,7,6,1,0.857143,0.25,0.5,1,2,3,4,50", {}, "m.csv");
  EXPECT_EQ(m.round, 3);
  EXPECT_EQ(m.env_steps, 1500);
  EXPECT_DOUBLE_EQ(m.wall_s, 50);
  EXPECT_TRUE(std::isnan(m.store_s));
  EXPECT_TRUE(std::isnan(m.collect.render_s));
  EXPECT_TRUE(std::isnan(m.checkpoint_s));
  // Written back under the whole header, the old cells are the same text.
  const std::string back = MetricsCsvRow(m);
  EXPECT_EQ(back.substr(0, back.find(",nan,nan,nan,nan,nan,nan")), "3,1500,300,40,9,2,7,6,1,0.857143,0.25,0.5,1,2,3,4,50");
}

TEST(RoundMetricsTest, RowsReadBackByName) {
  RoundMetrics m;
  m.round = 3;
  m.env_steps = 7846;
  m.subgoal_rewards = 12;
  m.reward_precision = std::nan("");
  m.eval_success = 0.75;
  m.min_success = 0.5;
  m.success = {0.5, 1.0};
  m.bc_loss = 0.123456789;
  const MetricsColumns skills{{"grasp_red", "red_on_blue"}};
  const std::string row = MetricsCsvRow(m, skills);
  EXPECT_EQ(row, "3,7846,0,0,0,0,12,0,nan,0.75,0.5,0.5,1,0.123457,0,0,0,0,0,0,0,0,0,0,0");
  const RoundMetrics back = ParseMetricsRow(MetricsCsvHeader(skills), row, skills, "metrics.csv");
  EXPECT_EQ(back.round, 3);
  EXPECT_EQ(back.env_steps, 7846);
  EXPECT_TRUE(std::isnan(back.reward_precision));
  EXPECT_THAT(back.success, ElementsAre(0.5, 1.0));
  EXPECT_DOUBLE_EQ(back.eval_success, 0.75);
  // A task run's row: its one goal's success.
  RoundMetrics t;
  t.eval_success = 0.25;
  const RoundMetrics tb = ParseMetricsRow(MetricsCsvHeader(), MetricsCsvRow(t), {}, "metrics.csv");
  EXPECT_THAT(tb.success, ElementsAre(0.25));
  EXPECT_DOUBLE_EQ(tb.min_success, 0.25);
}

TEST(RoundMetricsTest, ColumnsAreFoundByNameNotPosition) {
  const std::string header = "env_steps,round,eval_success,subgoal_missed,reward_precision,buffer_samples,"
                             "buffer_prefixes,env_rewards,subgoal_rewards,subgoal_rewards_true,episodes,bc_loss,"
                             "collect_s,infer_s,bc_s,eval_s,wall_s,extra_s";
  const RoundMetrics m = ParseMetricsRow(header, "500,2,0.5,1,1,0,0,0,0,0,10,nan,0,0,0,0,3,9", {}, "m.csv");
  EXPECT_EQ(m.round, 2);
  EXPECT_EQ(m.env_steps, 500);
  EXPECT_EQ(m.episodes, 10);
  EXPECT_DOUBLE_EQ(m.wall_s, 3);
}

TEST(RoundMetricsTest, BadRowsNameTheFileAndTheColumn) {
  const std::string header = MetricsCsvHeader();
  EXPECT_THAT(ErrorOf([&] { ParseMetricsRow(header, "1,2,3", {}, "run/metrics.csv"); }),
              HasSubstr("run/metrics.csv: a metrics row with 3 columns, expected 23"));
  std::string row = MetricsCsvRow(RoundMetrics{});
  row.replace(0, 1, "x");
  EXPECT_THAT(ErrorOf([&] { ParseMetricsRow(header, row, {}, "run/metrics.csv"); }), HasSubstr("(column round)"));
  EXPECT_THAT(ErrorOf([&] { ParseMetricsRow("round,env_steps", "1,2", {}, "m.csv"); }),
              HasSubstr("no column 'episodes'"));
}

}  // namespace
}  // namespace lcagent::agent
