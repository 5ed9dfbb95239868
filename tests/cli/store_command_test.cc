// `lcagent store info|verify|export` on a store built here with the library.
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/run_lcagent.h"
#include "core/caption.h"
#include "io/hdf5_file.h"
#include "store/lifelong_store.h"
#include "store/store_data.h"
#include "temp_dir.h"

namespace {

namespace fs = std::filesystem;
using lcagent::testing::RunLcagent;
using lcagent::testing::RunResult;
using ::testing::HasSubstr;

TEST(StoreCommandTest, InfoVerifyAndExport) {
  const lcagent::testing::TempDir tmp;
  const fs::path root = tmp.path();
  const std::string dir = (root / "store").string();
  const lcagent::store::StoreMeta meta = lcagent::testing::TestMeta(/*images=*/true);
  int64_t samples = 0, grasp = 0, grasp_solved = 0;
  std::array<int64_t, lcagent::kNumCaptions> captions{};
  {
    auto store = lcagent::store::LifelongStore::OpenForAppend(dir, meta);
    for (int s = 0; s < 2; ++s) {
      std::vector<lcagent::store::StoredEpisode> eps;
      for (int i = 0; i < 3; ++i) eps.push_back(lcagent::testing::TestEpisode(10 * s + i, 2 + i, meta));
      for (const auto& e : eps) {
        samples += e.actions_count();
        if (e.task == "Grasp the red object") {
          ++grasp;
          grasp_solved += e.reward_step > 0;
        }
        for (const auto& row : e.captions) {
          for (int c = 0; c < lcagent::kNumCaptions; ++c) captions[c] += row[c];
        }
      }
      store.Append(eps, "run_r" + std::to_string(s), "");
    }
  }

  RunResult r = RunLcagent("store info " + dir + " --json", "", /*merge=*/false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["shards"], 2);
  EXPECT_EQ(j["episodes"], 6);
  EXPECT_EQ(j["samples"], samples);
  EXPECT_EQ(j["observations"], samples + 6);
  EXPECT_EQ(j["images"], true);
  EXPECT_GT(j["bytes_per_step"].get<double>(), 0.0);
  if (grasp > 0) {
    EXPECT_EQ(j["tasks"]["Grasp the red object"]["episodes"], grasp);
    EXPECT_EQ(j["tasks"]["Grasp the red object"]["solved"], grasp_solved);
  }
  for (int c = 0; c < lcagent::kNumCaptions; ++c) {
    EXPECT_EQ(j["captions"][lcagent::CaptionText(lcagent::AllCaptions()[c])], captions[c]) << c;
  }
  r = RunLcagent("store info " + dir);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("per stored step"));
  EXPECT_THAT(r.out, HasSubstr("on (front_left, front_right, 16x16)"));
  EXPECT_THAT(r.out, HasSubstr("The red object is on top of the green object"));

  r = RunLcagent("store verify " + dir);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("2 shards, no problems"));

  const std::string out = (root / "all.hdf5").string();
  r = RunLcagent("store export " + dir + " " + out + " --json", "", /*merge=*/false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(r.out)["demos"], 6);
  EXPECT_EQ(lcagent::H5File::Open(out).GetIntAttribute("data", "total"), samples);

  // A truncated shard: verify lists it and exits 1; info still counts the rest.
  const std::string shard = dir + "/shards/000001_run_r1.hdf5";
  fs::resize_file(shard, fs::file_size(shard) / 2);
  r = RunLcagent("store verify " + dir);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr(shard));
  EXPECT_THAT(r.out, HasSubstr("lcagent store verify: error: 1 problem in store"));
  r = RunLcagent("store info " + dir + " --json", "", /*merge=*/false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(r.out)["unreadable_shards"], 1);
  EXPECT_EQ(nlohmann::json::parse(r.out)["episodes"], 3);
  r = RunLcagent("store info " + (root / "absent").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.out, HasSubstr("does not exist"));
}

}  // namespace
