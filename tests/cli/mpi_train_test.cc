// `mpirun -n 3 lcagent train` (rank 0 learns, ranks 1-2 collect) against a thread run of the same
// config: episodes depend only on the policy snapshot and their index, so the curves must be equal
// (all metrics.csv columns but the five timing ones). Skipped only where mpirun is not installed.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli/run_lcagent.h"
#include "temp_dir.h"

namespace {

using lcagent::testing::RunShell;
using lcagent::testing::TempDir;
using Result = lcagent::testing::RunResult;

// The mpirun prefix that works here: as root OpenMPI needs --allow-run-as-root; --oversubscribe
// lets 3 ranks share fewer cores.
std::string Mpirun(int ranks) {
#if defined(__SANITIZE_ADDRESS__)
  // OpenMPI's components, loaded with dlopen and unloaded at MPI_Finalize, leave blocks that
  // LeakSanitizer reports against "<unknown module>", where no suppression can name them; the
  // same code runs without MPI in the thread runs, whose leaks are checked.
  const std::string env = "env ASAN_OPTIONS=\"${ASAN_OPTIONS}:detect_leaks=0\" ";
#else
  const std::string env;
#endif
  return env + "mpirun " + (geteuid() == 0 ? "--allow-run-as-root " : "") + "--oversubscribe -n " +
         std::to_string(ranks) + " ";
}

bool HaveMpirun() { return std::system("command -v mpirun >/dev/null 2>&1") == 0; }

const char* kTrain =
    " train --task 'Grasp the red object' --rewards oracle --steps 600 --episodes-per-round 50 "
    "--eval-episodes 20 --actors 1 --seed 5 --quiet";

TEST(CliMpiTest, MpirunGivesTheThreadRunsCurve) {
  if (!HaveMpirun()) GTEST_SKIP() << "mpirun is not installed (Debian: openmpi-bin, scripts/install-deps.sh)";
  const TempDir tmp;
  const std::string mpi_dir = tmp / "mpi", thread_dir = tmp / "threads";
  const Result mpi = RunShell("timeout 600 " + Mpirun(3) + LCAGENT_BINARY + kTrain + " --out " + mpi_dir);
  ASSERT_EQ(mpi.exit_code, 0) << mpi.out;
  // --quiet keeps notices off stderr; the run's log file has them.
  auto log_of = [](const std::string& dir) {
    std::ifstream f(dir + "/lcagent.log");
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  };
  EXPECT_NE(log_of(mpi_dir).find("MPI: 2 actor ranks x 1 actor threads"), std::string::npos) << log_of(mpi_dir);
  EXPECT_EQ(mpi.out.find("error"), std::string::npos) << mpi.out;
  const Result threads = RunShell(std::string(LCAGENT_BINARY) + kTrain + " --out " + thread_dir);
  ASSERT_EQ(threads.exit_code, 0) << threads.out;
  EXPECT_EQ(threads.out.find("MPI:"), std::string::npos) << threads.out;
  EXPECT_EQ(log_of(thread_dir).find("MPI:"), std::string::npos) << log_of(thread_dir);
  EXPECT_NE(log_of(thread_dir).find("Grasp the red object | rewards oracle"), std::string::npos);
  const auto a = lcagent::testing::MetricsCurve(mpi_dir), b = lcagent::testing::MetricsCurve(thread_dir);
  ASSERT_GE(a.size(), 3u) << "header, round 0 and at least one training round";
  EXPECT_EQ(a, b);
}

TEST(CliMpiTest, ErrorOnRankZeroEndsTheJob) {
  if (!HaveMpirun()) GTEST_SKIP() << "mpirun is not installed (Debian: openmpi-bin, scripts/install-deps.sh)";
  // The planner refuses the task on rank 0 before any message is sent: the actor ranks, waiting
  // for the run config, must be aborted rather than left hanging.
  const TempDir tmp;
  const Result r = RunShell("timeout 120 " + Mpirun(3) + LCAGENT_BINARY +
                       " train --task 'Grasp the purple object' --rewards oracle --out " + (tmp / "refused"));
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_NE(r.exit_code, 124) << "the job hung: " << r.out;
  EXPECT_NE(r.out.find("lcagent train: error: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("purple"), std::string::npos) << r.out;
}

TEST(CliMpiTest, ErrorOnAnActorRankNamesTheRank) {
  if (!HaveMpirun()) GTEST_SKIP() << "mpirun is not installed (Debian: openmpi-bin, scripts/install-deps.sh)";
  // A relative --vlm path that exists in rank 0's working directory only (OpenMPI's MPMD syntax
  // gives the ranks different directories): the actor ranks cannot load the VLM, report it, and
  // rank 0 fails naming the rank instead of hanging.
  const TempDir tmp;
  const std::string root = tmp / "actor_error", learner = root + "/learner", actors = root + "/actors";
  std::filesystem::create_directories(learner);
  std::filesystem::create_directories(actors);
  std::filesystem::create_directory_symlink(std::string(LCAGENT_ASSET_DIR) + "/models/vlm", learner + "/vlm");
  const std::string args = std::string(" train --task 'Grasp the red object' --rewards vlm --vlm vlm --steps 100 "
                                       "--episodes-per-round 4 --eval-episodes 2 --actors 1 --quiet --out ") +
                           root + "/run";
  const Result r = RunShell("timeout 120 " + Mpirun(1) + "-wdir " + learner + " " + LCAGENT_BINARY + args + " : " +
                       "--oversubscribe -n 2 -wdir " + actors + " " + LCAGENT_BINARY + args);
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_NE(r.exit_code, 124) << "the job hung: " << r.out;
  EXPECT_NE(r.out.find("lcagent train: error: MPI actor rank 1: cannot load the VLM from vlm"), std::string::npos)
      << r.out;
}

// The pid of the process whose environment says OpenMPI rank `rank` and whose command line names
// `marker` (the run directory: this test's job only); 0 when there is none.
int PidOfRank(int rank, const std::string& marker) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream cmd(e.path() / "cmdline"), env(e.path() / "environ");
    const std::string c((std::istreambuf_iterator<char>(cmd)), std::istreambuf_iterator<char>());
    const std::string v((std::istreambuf_iterator<char>(env)), std::istreambuf_iterator<char>());
    if (c.find("lcagent") != std::string::npos && c.find(marker) != std::string::npos &&
        v.find(std::string("OMPI_COMM_WORLD_RANK=") + std::to_string(rank) + '\0') != std::string::npos) {
      return std::stoi(name);
    }
  }
  return 0;
}

int Lines(const std::string& path) {
  std::ifstream f(path);
  int n = 0;
  for (std::string line; std::getline(f, line);) n += !line.empty();
  return n;
}

TEST(CliMpiTest, ADeadActorRankIsNamedAndResumeContinuesTheCurve) {
  if (!HaveMpirun()) GTEST_SKIP() << "mpirun is not installed (Debian: openmpi-bin, scripts/install-deps.sh)";
  const TempDir tmp;
  const std::string dir = tmp / "killed", out = tmp / "job.out", rc = tmp / "job.rc";
  const std::string train = std::string(LCAGENT_BINARY) +
                            " train --task 'Grasp the red object' --rewards oracle --steps 800 --episodes-per-round 50 "
                            "--eval-episodes 5 --actors 1 --seed 6 --quiet";
  ASSERT_EQ(std::system(("(timeout 300 " + Mpirun(3) + train + " --out " + dir + " >" + out + " 2>&1; echo $? >" + rc +
                         ") &").c_str()), 0);
  // Kill actor rank 1 once the run has finished a round (header, round 0, round 1).
  for (int i = 0; i < 1200 && Lines(dir + "/metrics.csv") < 3 && !std::filesystem::exists(rc); ++i) usleep(100000);
  const int victim = PidOfRank(1, dir);
  ASSERT_GT(victim, 0) << "no rank 1 of this job is running";
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  for (int i = 0; i < 600 && Lines(rc) == 0; ++i) usleep(100000);
  std::ifstream f(out);
  const std::string said((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(said.find("lcagent train: error: MPI actor rank 1 (pid " + std::to_string(victim) + " on "),
            std::string::npos) << said;
  EXPECT_EQ(said.find("MPI actor rank 2 (pid"), std::string::npos) << "only the dead rank is named: " << said;
  EXPECT_NE(said.find("`lcagent train --resume " + dir + "`"), std::string::npos) << said;
  // As the line says: the same mpirun options and --resume continue the same curve.
  const Result resumed = RunShell("timeout 300 " + Mpirun(3) + std::string(LCAGENT_BINARY) + " train --resume " + dir +
                                  " --steps 800 --quiet");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  const Result reference = RunShell(train + " --out " + (tmp / "reference"));
  ASSERT_EQ(reference.exit_code, 0) << reference.out;
  const auto a = lcagent::testing::MetricsCurve(dir), b = lcagent::testing::MetricsCurve(tmp / "reference");
  ASSERT_GE(a.size(), 4u);
  EXPECT_EQ(a, b);
}

}  // namespace
