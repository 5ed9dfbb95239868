#include "planner/plan_cache.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "error_of.h"
#include "planner/planner_registry.h"
#include "planner/template_planner.h"
#include "temp_dir.h"

namespace lcagent {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;

// A planner that counts its calls, to see whether the cache answered.
class CountingPlanner : public Planner {
 public:
  explicit CountingPlanner(int* calls) : calls_(calls) {}
  PlanResult Plan(const std::string& instruction) override {
    ++*calls_;
    PlanResult r = TemplatePlanner().Plan(instruction);
    r.backend = Backend();
    r.model = Model();
    return r;
  }
  std::string Backend() const override { return "counting"; }
  std::string Model() const override { return "m1"; }

 private:
  int* calls_;
};

TEST(PlanCacheTest, AsksTheBackendOncePerInstruction) {
  int calls = 0;
  auto cache = std::make_shared<PlanCache>();
  CachedPlanner p(std::make_unique<CountingPlanner>(&calls), cache);
  const PlanResult a = p.Plan("Stack the red object on the blue object");
  EXPECT_FALSE(p.last_was_hit());
  const PlanResult b = p.Plan("  Stack the red  object on the blue object ");  // same after whitespace folding
  EXPECT_TRUE(p.last_was_hit());
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(a.subgoals, b.subgoals);
  p.Plan("Grasp the red object");
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(cache->size(), 2u);
}

TEST(PlanCacheTest, KeysIncludeBackendAndModel) {
  PlanCache cache;
  PlanResult r;
  r.subgoals = {GraspingCaption(Color::kRed)};
  cache.Store("t5", "dirA", "Grasp the red object", r);
  EXPECT_TRUE(cache.Find("t5", "dirA", "Grasp the red object"));
  EXPECT_FALSE(cache.Find("t5", "dirB", "Grasp the red object"));
  EXPECT_FALSE(cache.Find("http", "dirA", "Grasp the red object"));
}

TEST(PlanCacheTest, FailuresAreNotCached) {
  int calls = 0;
  CachedPlanner p(std::make_unique<CountingPlanner>(&calls), std::make_shared<PlanCache>());
  EXPECT_THROW(p.Plan("Grasp the purple object"), Error);
  EXPECT_THROW(p.Plan("Grasp the purple object"), Error);
  EXPECT_EQ(calls, 2);
  EXPECT_THROW(p.Plan(""), Error);
  EXPECT_EQ(calls, 2);  // the empty instruction is refused before the backend
}

TEST(PlanCacheTest, PersistsToJsonAcrossInstances) {
  const testing::TempDir tmp;
  const fs::path dir = tmp.path();
  const std::string path = (dir / "plans.json").string();
  int calls = 0;
  {
    CachedPlanner p(std::make_unique<CountingPlanner>(&calls), std::make_shared<PlanCache>(path));
    p.Plan("Stack all three objects");
  }
  ASSERT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  CachedPlanner q(std::make_unique<CountingPlanner>(&calls), std::make_shared<PlanCache>(path));
  const PlanResult r = q.Plan("Stack all three objects");
  EXPECT_TRUE(q.last_was_hit());
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(r.subgoals, DecomposeTask(TripleStackTask()));
  EXPECT_EQ(r.raw_text, TemplatePlanner().Plan("Stack all three objects").raw_text);
}

TEST(PlanCacheTest, CorruptFileIsAClearError) {
  const testing::TempDir tmp;
  const fs::path dir = tmp.path();
  const std::string path = (dir / "plans.json").string();
  std::ofstream(path) << "{not json";
  try {
    PlanCache c(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("delete the file"), std::string::npos) << e.what();
  }
  std::ofstream(path, std::ios::trunc)
      << R"({"format":"lcagent-plan-cache","version":1,"plans":[{"backend":"t","model":"m",)"
         R"("instruction":"i","subgoals":["The robot is dancing"],"raw_text":"","unmapped":[]}]})";
  EXPECT_THROW(PlanCache c(path), Error);
}

// The version must be the integer the cache writes: a float went through get<int>, a cast that
// is undefined behaviour out of range (1e30) and silently accepted 1.0.
TEST(PlanCacheTest, AVersionThatIsNotTheIntegerOneIsRefused) {
  const testing::TempDir tmp;
  const std::string path = (fs::path(tmp.path()) / "plans.json").string();
  for (const char* version : {"1.0", "1e30", "\"1\""}) {
    std::ofstream(path, std::ios::trunc) << R"({"format":"lcagent-plan-cache","version":)" << version << R"(,"plans":[]})";
    try {
      PlanCache c(path);
      ADD_FAILURE() << "accepted version " << version;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), AllOf(HasSubstr(path + "': version "), HasSubstr(", expected 1"))) << version;
    }
  }
}

TEST(PlannerRegistryTest, MakesBackendsByNameAndListsThemWhenUnknown) {
  PlannerOptions o;
  EXPECT_EQ(MakePlanner(o)->Backend(), "template");
  EXPECT_EQ(AllPlanners().front().name, std::string("template"));
  o.backend = "gpt9";
  try {
    MakePlanner(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("gpt9"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("template"), std::string::npos);
  }
}

TEST(PlannerRegistryTest, CachedPlannersShareOneCache) {
  auto cache = std::make_shared<PlanCache>();
  PlannerOptions o;
  auto a = MakeCachedPlanner(o, cache);
  auto b = MakeCachedPlanner(o, cache);
  a->Plan("Grasp the red object");
  b->Plan("Grasp the red object");
  EXPECT_FALSE(a->last_was_hit());
  EXPECT_TRUE(b->last_was_hit());
  EXPECT_EQ(cache->size(), 1u);
}

TEST(PlannerRegistryTest, ReadsThePlannerTableOfAConfig) {
  const testing::TempDir tmp;
  const fs::path dir = tmp.path();
  const std::string path = (dir / "c.toml").string();
  std::ofstream(path) << "[planner]\nbackend = \"http\"\nurl = \"http://127.0.0.1:9/v1\"\ntimeout_s = 2.5\nretries = 0\n";
  PlannerOptions o;
  ApplyPlannerConfig(path, &o);
  EXPECT_EQ(o.backend, "http");
  EXPECT_EQ(o.url, "http://127.0.0.1:9/v1");
  EXPECT_DOUBLE_EQ(o.timeout_s, 2.5);
  EXPECT_EQ(o.retries, 0);
  std::ofstream(path, std::ios::trunc) << "[planner]\nbakend = \"t5\"\n";
  EXPECT_THROW(ApplyPlannerConfig(path, &o), Error);
  std::ofstream(path, std::ios::trunc) << "[planner]\nretries = \"two\"\n";
  EXPECT_THROW(ApplyPlannerConfig(path, &o), Error);
}

TEST(PlannerRegistryTest, ThePlannerTableUsesTheFieldListsKeys) {
  const testing::TempDir tmp;
  const fs::path dir = tmp.path();
  const std::string path = (dir / "c.toml").string();
  std::ofstream(path) << "[planner]\nmodel = \"/m\"\nprompt = \"/p.txt\"\ncache = \"/c.json\"\nmax_new_tokens = 7\n"
                         "api_model = \"x\"\napi_key_env = \"K\"\ntimeout_s = 3\n";
  PlannerOptions o;
  ApplyPlannerConfig(path, &o);
  EXPECT_EQ(o.model_dir, "/m");
  EXPECT_EQ(o.prompt_path, "/p.txt");
  EXPECT_EQ(o.cache_path, "/c.json");
  EXPECT_EQ(o.max_new_tokens, 7);
  EXPECT_EQ(o.api_model, "x");
  EXPECT_EQ(o.api_key_env, "K");
  EXPECT_DOUBLE_EQ(o.timeout_s, 3.0);  // an integer is a number
  // "model_dir": the old JSON spelling of "model", read as a legacy alias.
  std::ofstream(path, std::ios::trunc) << "[planner]\nmodel_dir = \"/old\"\n";
  ApplyPlannerConfig(path, &o);
  EXPECT_EQ(o.model_dir, "/old");
  std::ofstream(path, std::ios::trunc) << "[planner]\nbakend = \"t5\"\n";
  EXPECT_THAT(ErrorOf([&] { ApplyPlannerConfig(path, &o); }),
              AllOf(HasSubstr(path), HasSubstr("unknown key planner.bakend"), HasSubstr("backend, prompt, model")));
  std::ofstream(path, std::ios::trunc) << "[planner]\nretries = \"two\"\n";
  EXPECT_THAT(ErrorOf([&] { ApplyPlannerConfig(path, &o); }),
              AllOf(HasSubstr(path), HasSubstr("planner.retries must be an integer")));
}

}  // namespace
}  // namespace lcagent
