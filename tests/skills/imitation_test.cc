// Reading a demonstration: the temporal filter and the order of first detections (pure), the task
// a sequence ends in, and a recorded tool demonstration read back by the embedded VLM.
#include "skills/imitation.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "skills/demonstration.h"
#include "core/assets.h"
#include "error_of.h"
#include "temp_dir.h"
#include "io/image_ops.h"
#include "io/video_reader.h"
#include "io/video_writer.h"
#include "vlm/detector.h"

namespace lcagent::skills {
namespace {

using namespace lcagent::agent;  // the layer below

using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;

const Caption kGraspRed = GraspingCaption(Color::kRed);
const Caption kRedOnBlue = OnTopCaption(Color::kRed, Color::kBlue);
const Caption kGraspGreen = GraspingCaption(Color::kGreen);
const Caption kGreenOnRed = OnTopCaption(Color::kGreen, Color::kRed);

// Frames whose caption c scores 0.9 where `on` has a 1 and 0.1 elsewhere.
std::vector<CaptionScores> Scores(const std::vector<std::pair<Caption, std::string>>& rows) {
  size_t n = 0;
  for (const auto& r : rows) n = std::max(n, r.second.size());
  std::vector<CaptionScores> s(n);
  for (auto& f : s) f.fill(0.1f);
  for (const auto& [c, on] : rows)
    for (size_t i = 0; i < on.size(); ++i)
      if (on[i] == '1') s[i][CaptionIndex(c)] = 0.9f;
  return s;
}

TEST(ImitationTest, FlickerShorterThanKIsIgnoredAndOrderFollowsFirstDetection) {
  const auto s = Scores({{kGraspGreen, "0110000000000"},   // a 2-frame blip: flicker
                         {kRedOnBlue, "0000001111111"},
                         {kGraspRed, "0011110000000"}});
  const auto d = DetectCaptions(s, 0.8, 3);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(AllCaptions()[d[0].caption], kGraspRed);
  EXPECT_EQ(d[0].first_frame, 2);
  EXPECT_EQ(AllCaptions()[d[1].caption], kRedOnBlue);
  EXPECT_EQ(d[1].first_frame, 6);
  EXPECT_EQ(SubgoalSequence(d), (std::vector<Caption>{kGraspRed, kRedOnBlue}));
  // With k = 2 the blip counts, and comes first.
  EXPECT_EQ(SubgoalSequence(DetectCaptions(s, 0.8, 2)), (std::vector<Caption>{kGraspGreen, kGraspRed, kRedOnBlue}));
  // A caption counted once, at its first run, even when it comes back later.
  const auto again = Scores({{kGraspRed, "01110000111"}, {kRedOnBlue, "00001111000"}});
  EXPECT_EQ(SubgoalSequence(DetectCaptions(again, 0.8, 3)), (std::vector<Caption>{kGraspRed, kRedOnBlue}));
  // What holds from the first frame on is the start, not a sub-goal of the demonstrator.
  const auto start = Scores({{kGreenOnRed, "111111111"}, {kGraspRed, "000111000"}});
  const auto d2 = DetectCaptions(start, 0.8, 3);
  EXPECT_EQ(InitialCaptions(d2), (std::vector<Caption>{kGreenOnRed}));
  EXPECT_EQ(SubgoalSequence(d2), (std::vector<Caption>{kGraspRed}));
  EXPECT_THAT(ErrorOf([&] { DetectCaptions(s, 0.8, 0); }), HasSubstr("k >= 1"));
}

TEST(ImitationTest, TheFinalConfigurationHoldsInTheLastKFrames) {
  const auto s = Scores({{kRedOnBlue, "0001111111"}, {kGreenOnRed, "0000000011"}, {kGraspGreen, "1111111111"}});
  EXPECT_EQ(FinalOnTop(s, 0.8, 3), (std::vector<Caption>{kRedOnBlue}));  // green on red only 2 frames; grasps never count
  EXPECT_TRUE(SameCaptions(FinalOnTop(s, 0.8, 2), {kGreenOnRed, kRedOnBlue}));
}

TEST(ImitationTest, TheTaskOfASequenceIsItsPlacements) {
  EXPECT_EQ(TaskOfSequence({kGraspRed, kRedOnBlue}), StackTask(Color::kRed, Color::kBlue));
  EXPECT_EQ(TaskOfSequence({kGraspRed, kRedOnBlue, kGraspGreen, kGreenOnRed}),
            SequenceTask({{Color::kRed, Color::kBlue}, {Color::kGreen, Color::kRed}}));
  EXPECT_EQ(TaskOfSequence({kRedOnBlue}), StackTask(Color::kRed, Color::kBlue));  // a grasp missed: still the placement
  EXPECT_EQ(TaskOfSequence({kGraspRed, kGraspGreen}), GraspTask(Color::kGreen));
  // Blue on red, then red (now a support) on green: cannot be made one after another.
  EXPECT_THAT(ErrorOf([] { TaskOfSequence({OnTopCaption(Color::kBlue, Color::kRed), OnTopCaption(Color::kRed, Color::kGreen)}); }),
              HasSubstr("cannot be made one after another"));
  EXPECT_THAT(ErrorOf([] { TaskOfSequence({}); }), HasSubstr("empty"));
  EXPECT_TRUE(SameCaptions({kRedOnBlue, kGreenOnRed}, {kGreenOnRed, kRedOnBlue}));
  EXPECT_FALSE(SameCaptions({kRedOnBlue}, {kRedOnBlue, kGreenOnRed}));
}

class ImitationVideoTest : public ::testing::Test {
 protected:
  const lcagent::testing::TempDir tmp_;
  const std::filesystem::path dir_ = tmp_.path();
};

TEST_F(ImitationVideoTest, ATooledDemonstrationIsReadAsItsPlan) {
  DemoSpec spec;
  spec.command = "Stack the red object on the blue object";
  spec.task = StackTask(Color::kRed, Color::kBlue);
  spec.embodiment = Embodiment::kTool;
  spec.seed = 4;
  spec.out = (dir_ / "demo.mp4").string();
  const DemoResult demo = RecordDemonstration(spec);
  ASSERT_TRUE(demo.solved);
  EXPECT_EQ(demo.TruthSequence(), demo.plan);  // the expert shows the plan's sub-goals, in order
  EXPECT_EQ(demo.FinalOnTop(), (std::vector<Caption>{kRedOnBlue}));
  const nlohmann::json sidecar = nlohmann::json::parse(std::ifstream(demo.sidecar));
  EXPECT_EQ(sidecar["truth"].size(), demo.truth.size());
  EXPECT_GT(demo.truth.size(), 40u);  // approach, grasp, carry, set down: many frames, not a jump

  const vlm::Detector detector = vlm::Detector::Load(AssetPath("models/vlm"));
  const VideoReading r = ReadDemonstrationVideo(detector, spec.out);
  EXPECT_EQ(r.frames.size(), demo.truth.size());  // every frame written is read back
  EXPECT_TRUE(r.resized);                         // 512x256 to 2 x 128x128
  EXPECT_THAT(r.Describe(), HasSubstr("resized to 2 views of 128x128"));
  EXPECT_EQ(SubgoalSequence(DetectCaptions(r.scores, detector.gamma(), 3)), demo.plan);
  EXPECT_EQ(FinalOnTop(r.scores, detector.gamma(), 3), (std::vector<Caption>{kRedOnBlue}));
}

TEST_F(ImitationVideoTest, AVideoWithoutFramesOrWithoutCaptionsReadsNothing) {
  const vlm::Detector detector = vlm::Detector::Load(AssetPath("models/vlm"));
  const std::string none = (dir_ / "none.mp4").string();
  VideoWriter(none, 256, 128, 30).Close();
  EXPECT_THAT(ErrorOf([&] { ReadDemonstrationVideo(detector, none); }), HasSubstr(none));
  // A video in which nothing happens: the basket at a demonstration's start, still, at another
  // size and rate (so it is resized).
  DemoSpec spec;
  spec.task = StackTask(Color::kRed, Color::kBlue);
  spec.embodiment = Embodiment::kTool;
  spec.seed = 4;
  spec.scale = 1;
  spec.out = (dir_ / "demo.mp4").string();
  RecordDemonstration(spec);
  RgbImage first;
  ASSERT_TRUE(VideoReader(spec.out).Next(first));
  const std::string still = (dir_ / "still.mp4").string();
  {
    VideoWriter w(still, 512, 256, 12);
    for (int i = 0; i < 20; ++i) w.AddFrame(Upscale(first, 2));
  }
  const VideoReading r = ReadDemonstrationVideo(detector, still);
  EXPECT_EQ(r.frames.size(), 20u);
  EXPECT_THAT(r.Describe(), HasSubstr("512x256 at 12 fps"));
  EXPECT_TRUE(DetectCaptions(r.scores, detector.gamma(), 3).empty());
}

}  // namespace
}  // namespace lcagent::skills
