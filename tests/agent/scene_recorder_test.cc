#include "agent/scene_recorder.h"

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/task.h"
#include "env/stack_env.h"
#include "error_of.h"
#include "temp_dir.h"

namespace lcagent::agent {
namespace {

using ::testing::HasSubstr;

TEST(SceneRecorderTest, TheTiledFrameIsBothViewsSideBySide) {
  const RenderConfig two;
  EXPECT_EQ(TiledWidth(two, 1), 256);
  EXPECT_EQ(TiledHeight(two, 2), 256);
  RenderConfig one = two;
  one.cameras = {"front_left"};
  EXPECT_EQ(TiledWidth(one, 2), 256);
  EXPECT_EQ(BandStyle(1).pixel_height, 10);
  EXPECT_EQ(BandStyle(2).pixel_height, 14);
}

TEST(SceneRecorderTest, FramesBandsAndTheVideo) {
  const testing::TempDir dir;
  StackEnv env(StackEnvConfig{}, ParseTask("Grasp the red object"));
  env.Reset(3);
  SceneRecording spec;
  spec.video = dir / "scene.mp4";
  SceneRecorder recorder(env.model(), spec);
  const RgbImage frame = recorder.Frame(env.model(), env.data());
  EXPECT_EQ(frame.width, 512);
  EXPECT_EQ(frame.height, 256);
  EXPECT_EQ(recorder.Blank(1).width, 256);
  const RgbImage banded = recorder.WithBand(frame, {"sub-goal 1/2", "VLM 0.91"});
  EXPECT_EQ(banded.width, 512);
  EXPECT_GT(banded.height, 256);
  recorder.AddToVideo(frame, 3);
  recorder.Close();
  ASSERT_NE(recorder.video(), nullptr);
  EXPECT_EQ(recorder.video()->frames(), 3);
  EXPECT_GT(std::filesystem::file_size(spec.video), 0u);
  // A video that cannot be written is an error naming it before any frame is made.
  SceneRecording bad;
  bad.video = dir / "no/such/dir/x.mp4";
  EXPECT_THAT(testing::ErrorOf([&] { SceneRecorder(env.model(), bad); }), HasSubstr(bad.video));
}

}  // namespace
}  // namespace lcagent::agent
