// Shipped VLMs by name: every row's directory is a loadable model under the assets, a name means
// its directory, a path means itself, and an existing directory of a shipped name wins.
#include "vlm/shipped_vlms.h"

#include <filesystem>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "core/assets.h"
#include "vlm/detector.h"

namespace lcagent::vlm {
namespace {

TEST(ShippedVlmsTest, EveryRowLoadsAndTheFirstIsTheDefault) {
  std::set<std::string> names;
  for (const ShippedVlm& row : ShippedVlms()) {
    EXPECT_TRUE(names.insert(row.name).second) << "two rows named " << row.name;
    const std::string dir = ResolveVlmDir(row.name);
    EXPECT_EQ(dir, AssetDir() + "/models/" + row.dir);
    const Detector d = Detector::Load(row.name);  // by name, through the loader
    EXPECT_GT(d.gamma(), 0.0) << row.name;
  }
  EXPECT_EQ(ResolveVlmDir(""), AssetDir() + "/models/" + ShippedVlms().front().dir);
  EXPECT_EQ(std::string(ShippedVlms().front().name), "embedded");
}

TEST(ShippedVlmsTest, APathIsItselfAndAnExistingDirectoryWinsOverAName) {
  EXPECT_EQ(ResolveVlmDir("/some/model"), "/some/model");
  EXPECT_EQ(ResolveVlmDir("no_such_model"), "no_such_model");
  const std::filesystem::path cwd = std::filesystem::current_path();
  const std::filesystem::path tmp = std::filesystem::path(::testing::TempDir()) / "shipped_vlms_cwd";
  std::filesystem::create_directories(tmp / "embedded");
  std::filesystem::current_path(tmp);
  EXPECT_EQ(ResolveVlmDir("embedded"), "embedded");
  std::filesystem::current_path(cwd);
}

}  // namespace
}  // namespace lcagent::vlm
