// `lcagent plan` end to end (skipped when the CLI binary has not been built).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "temp_dir.h"

namespace lcagent {
namespace {

// Runs the CLI with `args` (shell-quoted by the caller); returns stdout+stderr and sets *rc.
std::string RunCli(const std::string& args, int* rc) {
  const std::string cmd = std::string("'") + LCAGENT_BINARY + "' " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = p ? pclose(p) : -1;
  *rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

class PlanCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(LCAGENT_BINARY)) GTEST_SKIP() << "CLI not built: " << LCAGENT_BINARY;
  }
};

TEST_F(PlanCommandTest, PrintsOneSubgoalALine) {
  int rc = 0;
  EXPECT_EQ(RunCli("plan 'Stack the red object on the blue object'", &rc),
            "The robot is grasping the red object\nThe red object is on top of the blue object\n");
  EXPECT_EQ(rc, 0);
}

TEST_F(PlanCommandTest, JsonForScripts) {
  int rc = 0;
  const nlohmann::json j = nlohmann::json::parse(RunCli("plan --json 'Stack all three objects'", &rc));
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(j["backend"], "template");
  ASSERT_EQ(j["subgoals"].size(), 4u);
  EXPECT_EQ(j["subgoals"][3], "The green object is on top of the red object");
}

TEST_F(PlanCommandTest, BadInputIsOneErrorLine) {
  int rc = 0;
  std::string out = RunCli("plan ''", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("lcagent plan: error: the instruction is empty"), std::string::npos) << out;
  out = RunCli("plan 'Grasp the purple object'", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("unknown colour 'purple'"), std::string::npos) << out;
  out = RunCli("plan --planner t5 --model /nonexistent/dir 'Grasp the red object'", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("/nonexistent/dir"), std::string::npos) << out;
}

TEST_F(PlanCommandTest, ConfigFileSetsDefaultsAndFlagsWin) {
  const testing::TempDir tmp;
  const std::filesystem::path dir = tmp.path();
  const std::string config = (dir / "run.toml").string(), prompt = (dir / "prompt.txt").string();
  std::ofstream(prompt) << "Custom prompt. Task: {instruction}\n";
  std::ofstream(config) << "[planner]\nbackend = \"t5\"\nmodel = \"/nonexistent/from-config\"\nprompt = \"" << prompt
                        << "\"\n";
  int rc = 0;
  // From the config: the t5 backend and its (missing) model directory.
  std::string out = RunCli("plan --config '" + config + "' 'Grasp the red object'", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("/nonexistent/from-config"), std::string::npos) << out;
  // A flag beats the config; the config's other keys stay.
  out = RunCli("plan --config '" + config + "' --planner template 'Grasp the red object'", &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_EQ(out, "The robot is grasping the red object\n");
  out = RunCli("plan --config '" + config + "' --show-prompt 'Grasp the red object'", &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("Custom prompt. Task: Grasp the red object"), std::string::npos) << out;
  std::ofstream(config, std::ios::trunc) << "[planner]\nmodle = \"x\"\n";
  out = RunCli("plan --config '" + config + "' 'Grasp the red object'", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("unknown key planner.modle"), std::string::npos) << out;
}

TEST_F(PlanCommandTest, EveryPlannerOptionHasItsFlag) {
  int rc = 0;
  const std::string out = RunCli("plan --help", &rc);
  EXPECT_EQ(rc, 0);
  for (const char* flag : {"--planner", "--prompt", "--model", "--max-new-tokens", "--url", "--api", "--api-model",
                           "--api-key-env", "--timeout", "--retries", "--cache"}) {
    EXPECT_NE(out.find(std::string(flag) + " "), std::string::npos) << flag << "\n" << out;
  }
}

TEST_F(PlanCommandTest, ShowPromptFillsTheInstruction) {
  int rc = 0;
  const std::string out = RunCli("plan --show-prompt 'Stack all three objects'", &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_NE(out.find("Task: Stack all three objects\nSub-goals:"), std::string::npos) << out;
}

}  // namespace
}  // namespace lcagent
