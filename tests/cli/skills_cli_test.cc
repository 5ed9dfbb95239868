// `lcagent train-skills` and `lcagent run` as a user runs them: a scheduled command with its video,
// and every bad input of the issue refused with a message naming the problem.
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/run_lcagent.h"
#include "core/image.h"
#include "io/video_reader.h"
#include "io/video_writer.h"
#include "temp_dir.h"

namespace {

namespace fs = std::filesystem;
using lcagent::testing::RunLcagent;
using Result = lcagent::testing::RunResult;

const char* kSmall = "train-skills --rewards oracle --steps 100 --episodes-per-round 30 --eval-episodes 2 --actors 1 "
                     "--bc-steps 4 --seed 2 --quiet";

class SkillsCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = std::make_unique<lcagent::testing::TempDir>("SkillsCli");
    root_ = tmp_->path();
    const Result r = RunLcagent(std::string(kSmall) + " --out " + (root_ / "skills").string());
    ASSERT_EQ(r.exit_code, 0) << r.out;
  }
  static void TearDownTestSuite() { tmp_.reset(); }

  // A copy of the trained skills to damage.
  static fs::path Copy(const std::string& name) {
    const fs::path d = root_ / name;
    fs::remove_all(d);
    fs::copy(root_ / "skills", d, fs::copy_options::recursive);
    return d;
  }
  static std::string Run(const fs::path& skills, const std::string& command, const std::string& extra = "") {
    const Result r = RunLcagent("run --skills " + skills.string() + " '" + command + "' --quiet " + extra);
    EXPECT_EQ(r.exit_code, 1) << r.out;
    return r.out;
  }

  static std::unique_ptr<lcagent::testing::TempDir> tmp_;
  static fs::path root_;
};
std::unique_ptr<lcagent::testing::TempDir> SkillsCli::tmp_;
fs::path SkillsCli::root_;

TEST_F(SkillsCli, RunsACommandWithItsLogAndVideo) {
  const fs::path video = root_ / "run.mp4";
  const Result r = RunLcagent("run --skills " + (root_ / "skills").string() +
                                  " 'Stack the red object on the blue object' --episodes 3 --recover --video " +
                                  video.string() + " --log-episodes --json",
                              "", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["episodes"], 3);
  EXPECT_EQ(j["mode"], "closed-loop");
  ASSERT_EQ(j["plan"].size(), 2u);
  ASSERT_EQ(j["episode_log"].size(), 3u);
  for (const auto& e : j["episode_log"]) {
    EXPECT_FALSE(e["end"].get<std::string>().empty());
    for (const auto& s : e["steps"]) {
      EXPECT_TRUE(s.contains("skill"));
      EXPECT_EQ(s["vlm_scores"].size(), 2u);
    }
  }
  EXPECT_GT(fs::file_size(video), 1000u);
}

TEST_F(SkillsCli, ACommandNeedingASkillNeverLearnedIsRefusedBeforeActing) {
  const fs::path one = root_ / "one";
  const Result t = RunLcagent(std::string(kSmall) + " --skills 'The robot is grasping the red object' --out " + one.string());
  ASSERT_EQ(t.exit_code, 0) << t.out;
  const std::string out = Run(one, "Stack the red object on the blue object");
  EXPECT_NE(out.find("never learned: 'The red object is on top of the blue object'"), std::string::npos) << out;
}

TEST_F(SkillsCli, ACommandThePlannerRefusesNamesThePlanner) {
  const std::string out = Run(root_ / "skills", "Juggle the red object");
  EXPECT_NE(out.find("template planner refused 'Juggle the red object'"), std::string::npos) << out;
}

TEST_F(SkillsCli, SkillsOfAnotherVlmOrGridAreRefused) {
  const fs::path vlm = Copy("other_vlm");
  auto info = nlohmann::json::parse(std::ifstream(vlm / "skills.json"));
  info["vlm_sha256"] = std::string(64, 'a');
  std::ofstream(vlm / "skills.json") << info.dump();
  std::string out = Run(vlm, "Stack the red object on the blue object");
  EXPECT_NE(out.find("were trained with the VLM"), std::string::npos) << out;

  const fs::path grid = Copy("other_grid");
  auto config = nlohmann::json::parse(std::ifstream(grid / "config.json"));
  config["agent"]["policy"]["grid"] = 16;
  std::ofstream(grid / "config.json") << config.dump();
  out = Run(grid, "Stack the red object on the blue object");
  EXPECT_NE(out.find("32x32 grid"), std::string::npos) << out;
  EXPECT_NE(out.find("16x16"), std::string::npos) << out;
}

TEST_F(SkillsCli, AMissingOrTruncatedPolicyIsRefused) {
  const fs::path missing = Copy("missing");
  fs::remove(missing / "policy.safetensors");
  std::string out = Run(missing, "Stack all three objects");
  EXPECT_NE(out.find("has no policy.safetensors"), std::string::npos) << out;

  const fs::path cut = Copy("cut");
  fs::resize_file(cut / "policy.safetensors", fs::file_size(cut / "policy.safetensors") / 2);
  out = Run(cut, "Stack all three objects");
  EXPECT_NE(out.find("cannot load the skills' policy"), std::string::npos) << out;

  out = Run(root_ / "nowhere", "Stack all three objects");
  EXPECT_NE(out.find("is not a skills directory"), std::string::npos) << out;
}

// Imitation (issue 17): a demonstration video recorded, read and reproduced, with its pictures.
TEST_F(SkillsCli, ADemonstrationIsRecordedReadAndReproduced) {
  const fs::path demo = root_ / "demo.mp4";
  Result r = RunLcagent("demo-video --command 'Stack the red object on the blue object' --embodiment tool --seed 4 --out " +
                            demo.string() + " --json",
                        "", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["solved"].get<bool>());
  EXPECT_EQ(j["truth_sequence"], j["plan"]);
  EXPECT_TRUE(fs::exists(root_ / "demo.json"));
  const fs::path video = root_ / "imitation.mp4", strip = root_ / "strip.png";
  r = RunLcagent("imitate --skills " + (root_ / "skills").string() + " --video " + demo.string() + " --out-video " +
                     video.string() + " --strip " + strip.string() + " --json",
                 "", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["sequence"], (nlohmann::json{"The robot is grasping the red object", "The red object is on top of the blue object"}));
  EXPECT_EQ(j["demo_final_on_top"], (nlohmann::json{"The red object is on top of the blue object"}));
  EXPECT_EQ(j["mode"], "closed-loop");
  ASSERT_EQ(j["reproductions"].size(), 1u);
  EXPECT_TRUE(j["reproductions"][0].contains("final_on_top"));
  EXPECT_TRUE(j["video"]["resized"].get<bool>());  // 512x256 read as 2 views of 128x128
  EXPECT_GT(fs::file_size(video), 1000u);
  EXPECT_GT(fs::file_size(strip), 1000u);

  // Another size and frame rate: read as it is, and said so.
  const fs::path small = root_ / "small.mp4";
  ASSERT_EQ(RunLcagent("demo-video --command 'Stack the red object on the blue object' --embodiment tool --seed 4 "
                       "--scale 1 --fps 15 --quiet --out " + small.string()).exit_code, 0);
  r = RunLcagent("imitate --skills " + (root_ / "skills").string() + " --video " + small.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("256x128 at 15 fps"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2 views of 128x128 (the VLM's input)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("resized"), std::string::npos) << r.out;
}

TEST_F(SkillsCli, ImitationRefusesWhatItCannotReadOrDo) {
  const std::string skills = (root_ / "skills").string();
  auto imitate = [&](const fs::path& video, const std::string& skills_dir) {
    const Result r = RunLcagent("imitate --skills " + skills_dir + " --video " + video.string() + " --quiet");
    EXPECT_EQ(r.exit_code, 1) << r.out;
    return r.out;
  };
  const fs::path text = root_ / "notes.mp4";
  std::ofstream(text) << "not a video at all\n";
  std::string out = imitate(text, skills);
  EXPECT_NE(out.find("not a video"), std::string::npos) << out;

  const fs::path none = root_ / "none.mp4";
  lcagent::VideoWriter(none.string(), 256, 128, 30).Close();
  out = imitate(none, skills);
  EXPECT_NE(out.find(none.string()), std::string::npos) << out;

  // A video in which nothing happens: a demonstration's first frame, still.
  const fs::path start = root_ / "start.mp4", still = root_ / "still.mp4";
  ASSERT_EQ(RunLcagent("demo-video --command 'Stack the red object on the blue object' --embodiment tool --seed 4 --quiet "
                       "--out " + start.string()).exit_code, 0);
  {
    lcagent::RgbImage first;
    ASSERT_TRUE(lcagent::VideoReader(start.string()).Next(first));
    lcagent::VideoWriter w(still.string(), first.width, first.height, 30);
    for (int i = 0; i < 30; ++i) w.AddFrame(first);
  }
  out = imitate(still, skills);
  EXPECT_NE(out.find("nothing to imitate, nothing executed"), std::string::npos) << out;

  // A demonstration that needs a skill the library never learned.
  const fs::path only = root_ / "grasp_only";
  const Result t = RunLcagent(std::string(kSmall) + " --skills 'The robot is grasping the red object' --out " + only.string());
  ASSERT_EQ(t.exit_code, 0) << t.out;
  out = imitate(start, only.string());  // the stack demonstration recorded above
  EXPECT_NE(out.find("never learned: 'The red object is on top of the blue object'"), std::string::npos) << out;

  // demo-video's own bad input.
  Result r = RunLcagent("demo-video --command 'Juggle the red object' --out " + (root_ / "x.mp4").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("cannot demonstrate 'Juggle the red object'"), std::string::npos) << r.out;
  r = RunLcagent("demo-video --command 'Stack all three objects' --embodiment robot --out " + (root_ / "x.mp4").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("unknown embodiment 'robot'"), std::string::npos) << r.out;
}

}  // namespace

// The trained artefacts shipped in assets/models/ load with no directory given and do their job:
// the skills solve a two-object stack from 10 seeded starts, the stack policy evaluates, and the
// skills read and reproduce a hand demonstration (their VLM is the holders one).
TEST(ShippedArtefactsCli, TheShippedSkillsAndStackPolicyWorkWithNoDirectoryGiven) {
  Result r = RunLcagent("run 'Stack the green object on the red object' --episodes 10 --recover --json --quiet", "", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_NE(j["skills"].get<std::string>().find("models/skills"), std::string::npos) << j["skills"];
  EXPECT_GE(j["success"].get<double>(), 0.9) << r.out;
  r = RunLcagent("eval --episodes 10 --json --quiet", "", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["success"].get<double>(), 0.8) << r.out;
  EXPECT_NE(j["run"].get<std::string>().find("models/policy_stack"), std::string::npos) << j["run"];
  // A hand demonstration (demonstration 7 of the imitation results: Triple Stack) read exactly.
  lcagent::testing::TempDir tmp("ShippedArtefactsCli");
  const std::string demo = (fs::path(tmp.path()) / "hand.mp4").string();
  r = RunLcagent("demo-video --command 'Stack all three objects' --embodiment hand --seed 6000007 --out " + demo + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json truth = nlohmann::json::parse(std::ifstream(fs::path(tmp.path()) / "hand.json"));
  r = RunLcagent("imitate --video " + demo + " --seed 9000007 --json --quiet", "", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["sequence"], truth["plan"]) << r.out;
}
