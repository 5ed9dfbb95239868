// `lcagent train` as a user runs it: refusals, and a kill -9 followed by --resume.
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/run_lcagent.h"
#include "temp_dir.h"

namespace {

namespace fs = std::filesystem;

using Result = lcagent::testing::RunResult;
using lcagent::testing::TempDir;

// lcagent with `args`, stdout and stderr merged.
Result RunTrain(const std::string& args) { return lcagent::testing::RunLcagent(args); }

std::string ReadAll(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::vector<std::string> Curve(const fs::path& run) { return lcagent::testing::MetricsCurve(run.string()); }

const char* kSmallRun =
    "train --task 'Grasp the red object' --rewards oracle --steps 1200 --episodes-per-round 50 "
    "--eval-episodes 10 --bc-steps 10 --actors 1 --seed 4 --quiet";

TEST(TrainCli, RefusesAnExistingRunDirectory) {
  const TempDir tmp;
  const fs::path d = tmp / "exists";
  fs::create_directories(d);
  std::ofstream(d / "keep.txt") << "data";
  const Result r = RunTrain(std::string(kSmallRun) + " --out " + d.string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("--resume"), std::string::npos) << r.out;
  EXPECT_EQ(ReadAll(d / "keep.txt"), "data");
}

TEST(TrainCli, RefusedTaskAndBadRewardsAreOneLineErrors) {
  const TempDir tmp;
  const fs::path d = tmp / "refused";
  Result r = RunTrain("train --task 'Juggle the red object' --steps 10 --out " + d.string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("lcagent train: error:"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d));
  r = RunTrain("train --task 'Grasp the red object' --rewards magic --steps 10 --out " + d.string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("vlm"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d));
}

// Out-of-range values of today's options are refused by name before a run directory exists.
TEST(TrainCli, OutOfRangeEnvShareAndShardsAreRefused) {
  const TempDir tmp;
  const fs::path d = tmp / "ranges";
  for (const char* bad : {"--env-share 1", "--env-share -0.1", "--bc-shards 0", "--bc-shards 65", "--bc-shift -1"}) {
    const Result r = RunTrain(std::string(kSmallRun) + " " + bad + " --out " + d.string());
    EXPECT_NE(r.exit_code, 0) << bad << ": " << r.out;  // a CLI11 usage error (105)
    EXPECT_NE(r.out.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(d)) << bad;
  }
  const Result v = lcagent::testing::RunLcagent("vlm-train --data nowhere.h5 --out " + d.string() + " --pos-weight 0");
  EXPECT_NE(v.exit_code, 0) << v.out;
  EXPECT_NE(v.out.find("--pos-weight"), std::string::npos) << v.out;
  EXPECT_FALSE(fs::exists(d));
}

TEST(TrainCli, ABcShiftBeyondAQuarterOfTheGridIsRefused) {
  const TempDir tmp;
  const Result r = RunTrain(std::string(kSmallRun) + " --bc-shift 9 --out " + fs::path(tmp / "shift").string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("bc_shift must lie in [0, 8] cells"), std::string::npos) << r.out;
}

// The honesty check on a head without an object prior: untrained, its greedy policy stacks
// about as rarely as the grid head's (0.003 over 3,000 episodes; the pointer head's 0.20), so the
// stacking task is as sparse for it as the task itself. 1,000 greedy episodes at round 0.
TEST(TrainCli, TheUntrainedMixtureHeadRarelyStacks) {
  const TempDir tmp;
  const fs::path d = tmp / "round0";
  const Result r = RunTrain(
      "train --task 'Stack the red object on the blue object' --rewards env --policy-head mixture --steps 1 "
      "--episodes-per-round 1 --eval-episodes 1000 --seed 0 --quiet --out " + d.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream f(d / "metrics.csv");
  std::string header, row0;
  std::getline(f, header);
  std::getline(f, row0);
  const auto split = [](const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
    return out;
  };
  const std::vector<std::string> names = split(header), cells = split(row0);
  const auto at = std::find(names.begin(), names.end(), "eval_success") - names.begin();
  ASSERT_LT(std::size_t(at), cells.size()) << header;
  const double success = std::stod(cells[at]);
  std::printf("[ info ] untrained mixture head, stack red on blue: greedy success %.3f over 1,000 episodes\n", success);
  EXPECT_LE(success, 0.05);
}

TEST(TrainCli, KillNineThenResumeContinuesTheSameCurve) {
  const TempDir tmp;
  const fs::path straight = tmp / "straight", killed = tmp / "killed";
  const Result first = RunTrain(std::string(kSmallRun) + " --out " + straight.string());
  ASSERT_EQ(first.exit_code, 0) << first.out;
  EXPECT_EQ(first.out.find("train: round"), std::string::npos) << "--quiet shows no progress line: " << first.out;
  // The run's log file keeps the header and every round, whatever --quiet hides on stderr.
  const std::string log = ReadAll(straight / "lcagent.log");
  EXPECT_NE(log.find("Grasp the red object | rewards oracle | seed 4"), std::string::npos) << log;
  EXPECT_NE(log.find("round 3 |"), std::string::npos) << log;
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = std::string(LCAGENT_BINARY) + " " + kSmallRun + " --out " + killed.string() + " >/dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it once round 3 is checkpointed, wherever it is in round 4.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  bool seen = false;
  while (std::chrono::steady_clock::now() < deadline && !seen) {
    const std::string latest = ReadAll(killed / "checkpoints" / "LATEST");
    seen = latest >= "round_000003" && latest.rfind("round_", 0) == 0;
    if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(seen) << "no checkpoint of round 3 within 120 s";
  const Result r = RunTrain("train --resume " + killed.string() + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(Curve(straight), Curve(killed));
  EXPECT_GE(Curve(killed).size(), 5u);
  // lcagent eval inspects the finished run without touching it.
  const std::string metrics = ReadAll(killed / "metrics.csv");
  const Result e = lcagent::testing::RunLcagent("eval " + killed.string() + " --episodes 10 --json", "", false);
  ASSERT_EQ(e.exit_code, 0) << e.out;
  const nlohmann::json j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j.at("episodes").get<int>(), 10);
  EXPECT_GE(j.at("success").get<double>(), 0.0);
  int64_t picks = 0;
  for (const auto& [k, v] : j.at("picks").items()) picks += v.get<int64_t>();
  EXPECT_GE(picks, 10);  // every episode starts with a pick attempt
  EXPECT_EQ(ReadAll(killed / "metrics.csv"), metrics);
  EXPECT_NE(RunTrain("eval " + straight.string() + "_missing").out.find("not a run directory"), std::string::npos);
}

}  // namespace

namespace {

// bench policy prints its figures as JSON: positive rates, and the kernel and torch latencies apart.
TEST(TrainCli, BenchPolicyReportsActAndBc) {
  const Result r = lcagent::testing::RunLcagent("bench policy --seconds 0.05 --batch 32 --shards 1 --json", "", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"act_us", "act_cpu_us", "torch_forward_us", "bc_samples_per_s"}) {
    EXPECT_GT(j.at(key).get<double>(), 0.0) << key;
  }
  EXPECT_EQ(j.at("bc_batch").get<int>(), 32);
  EXPECT_GT(j.at("parameters").get<int>(), 0);
}

TEST(TrainCli, BenchTrainReportsTheLoopAgainstTheEnv) {
  const Result r = lcagent::testing::RunLcagent(
      "bench train --rounds 2 --episodes-per-round 10 --rewards oracle --actors 1 --env-steps 20 --json", "", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"sustained_env_steps_per_s", "env_alone_steps_per_s", "sustained_over_env_alone",
                          "bc_samples_per_s", "learner_episodes_per_s", "actor_episodes_per_s"}) {
    EXPECT_GT(j.at(key).get<double>(), 0.0) << key;
  }
  EXPECT_EQ(j.at("rounds").get<int>(), 2);
  EXPECT_GT(j.at("phase_medians_per_round").at("collect_env_actor_s").get<double>(), 0.0) << r.out;
  EXPECT_TRUE(j.at("round_time_growth_last10_over_rounds_2_11").is_null());  // too few rounds to say
  // The reference is the mean of the env-alone runs before and after the loop, on as many threads
  // as actors, without rendering for a reward source that renders nothing.
  const auto around = j.at("env_alone_before_after");
  EXPECT_DOUBLE_EQ(j.at("env_alone_steps_per_s").get<double>(), 0.5 * (around[0].get<double>() + around[1].get<double>()));
  EXPECT_EQ(j.at("env_alone_threads").get<int>(), 1);
  EXPECT_FALSE(j.at("env_alone_rendered").get<bool>());
}

}  // namespace
