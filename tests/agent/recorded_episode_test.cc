#include "agent/recorded_episode.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/task.h"
#include "error_of.h"

namespace lcagent::agent {
namespace {

using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;

RecordingSpec TwoRandomSteps(const std::string& name) {
  RecordingSpec spec;
  spec.task = ParseTask("Grasp the red object");
  spec.seed = 3;
  spec.random_steps = 2;
  spec.video = false;
  spec.out_dir = (std::filesystem::path(::testing::TempDir()) / (name + "_" + std::to_string(::getpid()))).string();
  std::filesystem::remove_all(spec.out_dir);
  return spec;
}

TEST(RecordedEpisodeTest, WritesFramesAndTheEpisodeJson) {
  RecordingSpec spec = TwoRandomSteps("recorded");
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
  RecordingSpec spec = TwoRandomSteps("recorded_video");
  spec.random_steps = 1;
  spec.video = true;
  spec.video_scale = 1;
  spec.video_every = 64;
  const nlohmann::json j = RecordEpisode(spec);
  EXPECT_GT(j.at("video").at("frames").get<int>(), 0);
  EXPECT_GT(std::filesystem::file_size(spec.out_dir + "/episode.mp4"), 0u);
}

TEST(RecordedEpisodeTest, AnOutputThatIsAFileIsRefused) {
  RecordingSpec spec = TwoRandomSteps("recorded_file");
  std::ofstream(spec.out_dir) << "x";
  EXPECT_THAT(ErrorOf([&] { RecordEpisode(spec); }), HasSubstr("'" + spec.out_dir + "' exists and is not a directory"));
}

// The last write (episode.json) is checked like the frames: a failure names the file.
TEST(RecordedEpisodeTest, AFailedFinalWriteNamesThePath) {
  RecordingSpec spec = TwoRandomSteps("recorded_final");
  std::filesystem::create_directories(spec.out_dir + "/episode.json");  // a directory where the file goes
  EXPECT_THAT(ErrorOf([&] { RecordEpisode(spec); }), HasSubstr("'" + spec.out_dir + "/episode.json'"));
}

TEST(RecordedEpisodeTest, ActionsOutsideTheWorkspaceFailBeforeAnyFile) {
  RecordingSpec spec = TwoRandomSteps("recorded_bad_action");
  spec.actions = {{0.0, 0.0}, {5.0, 0.0}};
  EXPECT_NE(ErrorOf([&] { RecordEpisode(spec); }), "");
  EXPECT_FALSE(std::filesystem::exists(spec.out_dir + "/step_00_front_left.png"));
}

}  // namespace
}  // namespace lcagent::agent
