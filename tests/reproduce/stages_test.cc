#include "reproduce/stages.h"

#include <algorithm>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "core/error.h"

namespace lcagent::reproduce {
namespace {

std::set<std::string> Stages(const std::vector<Job>& jobs) {
  std::set<std::string> s;
  for (const Job& j : jobs) s.insert(j.stage);
  return s;
}

TEST(Stages, TheQuickScaleRunsThePointerHeadTheShippedSkillsAndOneHandVideo) {
  const std::vector<Job> jobs = PlanJobs({Scale::kQuick, 0});
  EXPECT_EQ(Stages(jobs), (std::set<std::string>{"sparseness", "explore-pointer", "reuse", "skills", "imitation"}));
  std::set<std::string> ids;
  for (const Job& j : jobs) ids.insert(j.id);
  for (const char* id : {"explore/pointer/stack_red_on_blue/vlm_seed0", "explore/pointer/stack_red_on_blue/env_seed0",
                         "explore/pointer/triple_stack/vlm_seed0", "explore/pointer/triple_stack/env_seed0",
                         "imitation/shipped/demos/hand/demo00", "imitation/shipped/read/hand/demo00"})
    EXPECT_TRUE(ids.count(id)) << id;
  for (const Job& j : jobs) {
    EXPECT_EQ(j.id.find("seed1"), std::string::npos) << "quick has one seed: " << j.id;
    EXPECT_EQ(std::find(j.args.begin(), j.args.end(), "--skills"), j.args.end()) << "quick uses the shipped skills";
  }
}

TEST(Stages, TheFullScaleHasEveryHeadTheStudyAndTheImitationVlmAndMoreSeeds) {
  const std::vector<Job> full = PlanJobs({Scale::kFull, 0});
  EXPECT_EQ(Stages(full), (std::set<std::string>{"sparseness", "vlm-study", "explore-pointer", "explore-grid",
                                                 "explore-mixture", "reuse", "skills", "imitation"}));
  int grid_oracle = 0, grid_seed2 = 0;
  for (const Job& j : full) {
    grid_oracle += j.id.rfind("explore/grid/", 0) == 0 && j.id.find("oracle") != std::string::npos;
    grid_seed2 += j.id.rfind("explore/grid/", 0) == 0 && j.id.find("seed2") != std::string::npos;
  }
  EXPECT_EQ(grid_oracle, 3);  // the oracle on the first seed of each task
  for (const Job& j : full) {  // the grid head is evaluated after every K-th round, the others after each
    const bool every_k = std::find(j.args.begin(), j.args.end(), "--eval-every") != j.args.end();
    if (j.args.front() == "train") EXPECT_EQ(every_k, j.stage == "explore-grid") << j.id;
  }
  EXPECT_EQ(grid_seed2, 6);   // ours and the baseline on three tasks
  EXPECT_EQ(SeedCount({Scale::kFull, 5}), 5);
  EXPECT_EQ(SeedCount({Scale::kQuick, 0}), 1);
}

TEST(Stages, IdsAreUniqueAndEveryJobReadsOnlyEarlierOnes) {
  for (Scale scale : {Scale::kQuick, Scale::kFull}) {
    std::set<std::string> seen;
    for (const Job& j : PlanJobs({scale, 2})) {
      EXPECT_TRUE(seen.insert(j.id).second) << j.id;
      for (const std::string& a : j.after) EXPECT_TRUE(seen.count(a)) << j.id << " reads " << a;
      EXPECT_GT(j.cost_s, 0) << j.id;
      if (!j.resume_args.empty()) {
        EXPECT_FALSE(j.resume_marker.empty()) << j.id;
      }
    }
  }
}

// A quick report continued with --full keeps the quick runs: a job of both scales is the same job.
TEST(Stages, AJobInBothScalesHasTheSameFlags) {
  std::map<std::string, std::vector<std::string>> quick;
  for (const Job& j : PlanJobs({Scale::kQuick, 0})) quick[j.id] = j.args;
  int shared = 0;
  for (const Job& j : PlanJobs({Scale::kFull, 0})) {
    if (!quick.count(j.id)) continue;
    ++shared;
    EXPECT_EQ(quick[j.id], j.args) << j.id;
  }
  EXPECT_GE(shared, 6);
}

TEST(Stages, TrainJobsResumeFromTheirCheckpointAndNameWhatAnAdoptedRunMustMatch) {
  for (const Job& j : PlanJobs({Scale::kFull, 0}, {"explore-mixture"})) {
    ASSERT_EQ(j.args.front(), "train");
    EXPECT_EQ(j.resume_args[1], "--resume");
    EXPECT_EQ(j.resume_marker, "config.json");
    EXPECT_EQ(j.expect["policy.head"], "mixture");
    EXPECT_EQ(j.expect["bc_symmetry"], true);
    EXPECT_EQ(j.expect["bc_shift"], 4);
    EXPECT_TRUE(j.expect.contains("task") && j.expect.contains("rewards") && j.expect.contains("seed"));
  }
}

TEST(Stages, OnlyChoosesStagesAndAnUnknownNameIsRefusedWithTheClosest) {
  const std::vector<Job> jobs = PlanJobs({Scale::kQuick, 0}, ParseStageList("skills, imitation"));
  EXPECT_EQ(Stages(jobs), (std::set<std::string>{"skills", "imitation"}));
  EXPECT_TRUE(ParseStageList("").empty());
  try {
    ParseStageList("skills,explore-pointr");
    FAIL() << "an unknown stage was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'explore-pointr'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("did you mean 'explore-pointer'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lcagent::reproduce
