#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "error_of.h"
#include "planner/planner_registry.h"
#include "temp_dir.h"

namespace lcagent {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::ErrorOf;

// A table or key meant for another command is refused, not ignored.
TEST(PlannerConfigTest, OtherTablesAndKeysAreRefusedByName) {
  const testing::TempDir dir;
  const std::string path = dir / "c.toml";
  PlannerOptions o;
  std::ofstream(path) << "[planner]\nbackend = \"template\"\n[train]\nseed = 3\n";
  EXPECT_THAT(ErrorOf([&] { ApplyPlannerConfig(path, &o); }),
              AllOf(HasSubstr(path), HasSubstr("unknown table [train]"), HasSubstr("only the [planner] table")));
  std::ofstream(path, std::ios::trunc) << "backend = \"t5\"\n";
  EXPECT_THAT(ErrorOf([&] { ApplyPlannerConfig(path, &o); }), HasSubstr("unknown key 'backend'"));
  std::ofstream(path, std::ios::trunc) << "[planner]\nbackend = \"template\"\n";
  ApplyPlannerConfig(path, &o);
  EXPECT_EQ(o.backend, "template");
}

}  // namespace
}  // namespace lcagent
