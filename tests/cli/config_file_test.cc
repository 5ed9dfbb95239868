// `--config FILE.toml` and `--print-config` (cli/config_file.h): a run's command.toml repeats it,
// flags on the command line win over the file, bad files are refused naming the key, and the
// shipped configs/ are what the binary prints.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli/run_lcagent.h"
#include "temp_dir.h"

namespace {

using lcagent::testing::MetricsCurve;
using lcagent::testing::RunLcagent;
using lcagent::testing::RunResult;
using lcagent::testing::TempDir;

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void Write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

const char kSmallTrain[] = "train --steps 200 --episodes-per-round 20 --eval-episodes 3 --bc-steps 4 --actors 1 --quiet ";

TEST(ConfigFileTest, ARunsCommandTomlRepeatsItAndFlagsWinWhereverTheyStand) {
  const TempDir tmp;
  ASSERT_EQ(RunLcagent(std::string(kSmallTrain) + "--seed 5 --out " + (tmp / "a")).exit_code, 0);
  const std::string toml = tmp / "a/command.toml";
  ASSERT_TRUE(std::filesystem::exists(toml));
  EXPECT_NE(Read(toml).find("\nseed = 5\n"), std::string::npos) << Read(toml);
  EXPECT_EQ(Read(toml).find("\nout ="), std::string::npos) << "the run's directory is not in its config";

  ASSERT_EQ(RunLcagent("train --quiet --config " + toml + " --out " + (tmp / "b")).exit_code, 0);
  EXPECT_EQ(MetricsCurve(tmp / "b"), MetricsCurve(tmp / "a"));
  EXPECT_EQ(Read(tmp / "b/command.toml"), Read(toml));

  // A flag before --config and one after it both beat the file.
  ASSERT_EQ(RunLcagent("train --seed 6 --quiet --config " + toml + " --bc-steps 2 --out " + (tmp / "c")).exit_code, 0);
  const std::string c = Read(tmp / "c/command.toml");
  EXPECT_NE(c.find("\nseed = 6\n"), std::string::npos) << c;
  EXPECT_NE(c.find("\nbc-steps = 2\n"), std::string::npos) << c;
  EXPECT_NE(c.find("\nsteps = 200\n"), std::string::npos) << c;
}

TEST(ConfigFileTest, ABadFileIsRefusedNamingTheKeyAndNothingIsWritten) {
  const TempDir tmp;
  const std::string file = tmp / "bad.toml", out = tmp / "never";
  struct Case {
    std::string body, want;
  };
  const std::vector<Case> cases = {
      {"bc-stepz = 3\n", "unknown key 'bc-stepz': lcagent train has no --bc-stepz; did you mean 'bc-steps'?"},
      {"out = \"elsewhere\"\n", "'out' cannot come from a config file: give --out on the command line"},
      {"[agent]\nseed = 3\n", "[agent] is a table"},
      {"seed = \n", "bad.toml:1:"},
      {"seed = [1, 2]\n", "'seed' takes one value, the file gives 2"},
      {"seed = 1979-05-27\n", "'seed' is a date or time"},
  };
  for (const Case& k : cases) {
    Write(file, k.body);
    const RunResult r = RunLcagent("train --config " + file + " --out " + out);
    EXPECT_EQ(r.exit_code, 1) << k.body << r.out;
    EXPECT_NE(r.out.find(k.want), std::string::npos) << k.body << r.out;
    EXPECT_FALSE(std::filesystem::exists(out)) << k.body;
  }
  // Underscores read as dashes; a value of the wrong kind is CLI11's conversion error, naming the flag.
  Write(file, "bc_steps = \"many\"\n");
  const RunResult r = RunLcagent("train --config " + file + " --out " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("--bc-steps"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// A float is written as the reader gives it back, always as a TOML float, so a file printed from a
// file prints the same again ("221e30" is 2.21e+32; "-0e3" keeps its sign; found by fuzzing).
TEST(ConfigFileTest, FloatsAreWrittenAsTheyAreReadBack) {
  const TempDir tmp;
  Write(tmp / "f.toml", "lr = 221e30\nprefix-decay = -0e3\ntemperature = 2\n");
  const RunResult once = RunLcagent("train --config " + (tmp / "f.toml") + " --print-config", "", false);
  ASSERT_EQ(once.exit_code, 0) << once.out;
  EXPECT_NE(once.out.find("\nlr = 2.21e+32\n"), std::string::npos) << once.out;
  EXPECT_NE(once.out.find("\nprefix-decay = -0.0\n"), std::string::npos) << once.out;
  EXPECT_NE(once.out.find("\ntemperature = 2.0\n"), std::string::npos) << once.out;
  Write(tmp / "g.toml", once.out);
  EXPECT_EQ(RunLcagent("train --config " + (tmp / "g.toml") + " --print-config", "", false).out, once.out);
}

// configs/ holds one commented file per command; each is exactly what the binary prints for it, so a
// changed default or a new flag shows here (regenerate: lcagent CMD --config configs/CMD.toml
// --print-config > configs/CMD.toml).
TEST(ConfigFileTest, TheShippedConfigsAreWhatTheBinaryPrints) {
  const std::string dir = std::string(LCAGENT_ASSET_DIR) + "/../configs";
  for (const char* command : {"train", "train-skills", "curriculum", "vlm-train", "run"}) {
    const std::string file = dir + "/" + command + ".toml";
    ASSERT_TRUE(std::filesystem::exists(file)) << file;
    const RunResult r = RunLcagent(std::string(command) + " --config " + file + " --print-config", "", false);
    ASSERT_EQ(r.exit_code, 0) << command << r.out;
    EXPECT_EQ(r.out, Read(file)) << file << " is stale: regenerate it with lcagent " << command << " --config " << file
                                 << " --print-config";
  }
}

}  // namespace
