#include "agent/recorded_episode.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/task.h"
#include "error_of.h"
#include "temp_dir.h"

namespace lcagent::agent {
namespace {

using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;
using lcagent::testing::TempDir;

// Two random steps recorded into `out_dir` (a path that does not exist yet).
RecordingSpec TwoRandomSteps(const std::string& out_dir) {
  RecordingSpec spec;
  spec.task = ParseTask("Grasp the red object");
  spec.seed = 3;
  spec.random_steps = 2;
  spec.video = false;
  spec.out_dir = out_dir;
  return spec;
}

TEST(RecordedEpisodeTest, WritesFramesAndTheEpisodeJson) {
  const TempDir tmp;
  RecordingSpec spec = TwoRandomSteps(tmp / "recorded");
  const nlohmann::json j = RecordEpisode(spec);
  const int steps = static_cast<int>(j.at("steps").size());
  ASSERT_GE(steps, 2);  // the reset state and at least one step (a grasp may end it early)
  EXPECT_EQ(j.at("steps")[0].at("step"), 0);
  EXPECT_TRUE(j.at("steps")[1].contains("action"));
  for (int k = 0; k < steps; ++k) {
    for (const char* camera : {"front_left", "front_right", "both"}) {
      const std::string f = spec.out_dir + "/step_0" + std::to_string(k) + "_" + camera + ".png";
      EXPECT_TRUE(std::filesystem::exists(f)) << f;
    }
  }
  EXPECT_FALSE(j.contains("video"));
  std::ifstream in(spec.out_dir + "/episode.json");
  EXPECT_EQ(nlohmann::json::parse(in), j);
}

TEST(RecordedEpisodeTest, WritesTheVideoWhenAsked) {
  const TempDir tmp;
  RecordingSpec spec = TwoRandomSteps(tmp / "recorded_video");
  spec.random_steps = 1;
  spec.video = true;
  spec.video_scale = 1;
  spec.video_every = 64;
  const nlohmann::json j = RecordEpisode(spec);
  EXPECT_GT(j.at("video").at("frames").get<int>(), 0);
  EXPECT_GT(std::filesystem::file_size(spec.out_dir + "/episode.mp4"), 0u);
}

TEST(RecordedEpisodeTest, AnOutputThatIsAFileIsRefused) {
  const TempDir tmp;
  RecordingSpec spec = TwoRandomSteps(tmp / "recorded_file");
  std::ofstream(spec.out_dir) << "x";
  EXPECT_THAT(ErrorOf([&] { RecordEpisode(spec); }), HasSubstr("'" + spec.out_dir + "' exists and is not a directory"));
}

// The last write (episode.json) is checked like the frames: a failure names the file.
TEST(RecordedEpisodeTest, AFailedFinalWriteNamesThePath) {
  const TempDir tmp;
  RecordingSpec spec = TwoRandomSteps(tmp / "recorded_final");
  std::filesystem::create_directories(spec.out_dir + "/episode.json");  // a directory where the file goes
  EXPECT_THAT(ErrorOf([&] { RecordEpisode(spec); }), HasSubstr("'" + spec.out_dir + "/episode.json'"));
}

TEST(RecordedEpisodeTest, ActionsOutsideTheWorkspaceFailBeforeAnyFile) {
  const TempDir tmp;
  RecordingSpec spec = TwoRandomSteps(tmp / "recorded_bad_action");
  spec.actions = {{0.0, 0.0}, {5.0, 0.0}};
  EXPECT_NE(ErrorOf([&] { RecordEpisode(spec); }), "");
  EXPECT_FALSE(std::filesystem::exists(spec.out_dir + "/step_00_front_left.png"));
}

}  // namespace
}  // namespace lcagent::agent
