#include "reproduce/job_runner.h"

#include <sys/file.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/files.h"
#include "temp_dir.h"

namespace lcagent::reproduce {
namespace {

namespace fs = std::filesystem;

// A stand-in for the lcagent binary: logs its arguments to CALLS, then acts on its first one.
//   ok ARGS...      prints {"ok": true}
//   refuse          says why on stderr and exits 1
//   crash-once DIR  is killed by a signal the first time (DIR/crashed marks it), then prints {}
//   fail            exits 3
std::string FakeBinary(const testing::TempDir& tmp) {
  const std::string path = tmp / "fake_lcagent";
  WriteTextFile(path,
                "#!/bin/sh\n"
                "echo \"$*\" >> " + (tmp / "calls") + "\n"
                "case \"$1\" in\n"
                "  ok) echo '{\"ok\": true}' ;;\n"
                "  refuse) echo 'imitate: the sequence is impossible' >&2; exit 1 ;;\n"
                "  crash-once) if [ -e \"$2/crashed\" ]; then echo '{}'; else touch \"$2/crashed\"; kill -9 $$; fi ;;\n"
                "  *) exit 3 ;;\n"
                "esac\n");
  fs::permissions(path, fs::perms::owner_all);
  return path;
}

std::vector<std::string> Calls(const testing::TempDir& tmp) {
  std::vector<std::string> lines;
  std::ifstream in(tmp / "calls");
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

Job MakeJob(const std::string& id, std::vector<std::string> args) {
  Job j;
  j.id = id;
  j.stage = "test";
  j.args = std::move(args);
  return j;
}

RunnerOptions Options(const testing::TempDir& tmp) {
  RunnerOptions o;
  o.report = tmp / "report";
  o.binary = FakeBinary(tmp);
  o.revision = "abc";
  o.progress = false;
  return o;
}

TEST(JobRunner, RunsEveryJobAndASecondCallSkipsWhatIsDone) {
  testing::TempDir tmp;
  const RunnerOptions o = Options(tmp);
  const std::vector<Job> jobs = {MakeJob("a/one", {"ok", "{dir}"}), MakeJob("a/two", {"ok", "{report}"})};
  std::vector<JobOutcome> out = RunJobs(jobs, o);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].state, JobState::kRan);
  EXPECT_EQ(out[1].state, JobState::kRan);
  EXPECT_EQ(ReadJsonFile(o.report + "/a/one.json")["ok"], true);
  EXPECT_TRUE(fs::is_directory(o.report + "/a/one"));
  std::vector<std::string> calls = Calls(tmp);
  std::sort(calls.begin(), calls.end());  // the two ran at once, in either order
  EXPECT_EQ(calls, (std::vector<std::string>{"ok " + o.report, "ok " + o.report + "/a/one"}))
      << "{dir} and {report} expanded";
  EXPECT_EQ(ReadJsonFile(o.report + "/a/one.job.json")["revision"], "abc");

  out = RunJobs(jobs, o);
  EXPECT_EQ(out[0].state, JobState::kDoneBefore);
  EXPECT_EQ(out[1].state, JobState::kDoneBefore);
  EXPECT_EQ(Calls(tmp).size(), 2u) << "nothing ran again";
}

TEST(JobRunner, AJobCutShortContinuesWithItsResumeFlagsWhenItsMarkerIsThere) {
  testing::TempDir tmp;
  const RunnerOptions o = Options(tmp);
  Job j = MakeJob("run", {"ok", "new"});
  j.resume_args = {"ok", "resume"};
  j.resume_marker = "config.json";
  fs::create_directories(o.report + "/run");
  WriteTextFile(o.report + "/run/config.json", "{}");  // what an interrupted run leaves
  WriteTextFile(o.report + "/run.elapsed", "100.0\n");   // and the time the killed call had spent on it
  const std::vector<JobOutcome> out = RunJobs({j}, o);
  EXPECT_EQ(Calls(tmp), std::vector<std::string>{"ok resume"});
  EXPECT_TRUE(fs::exists(o.report + "/run/config.json")) << "a resumed job keeps its directory";
  // Its time is the whole of it: the earlier call's part and this one's.
  ASSERT_EQ(out.size(), 1u);
  EXPECT_GE(out[0].wall_s, 100.0);
  EXPECT_LT(out[0].wall_s, 160.0);
  EXPECT_FALSE(fs::exists(o.report + "/run.elapsed"));
}

TEST(JobRunner, AJobStartedAfreshDropsTheTimeOfAnEarlierCallsRun) {
  testing::TempDir tmp;
  const RunnerOptions o = Options(tmp);
  fs::create_directories(o.report);
  WriteTextFile(o.report + "/run.elapsed", "100.0\n");  // no checkpoint to resume from: that time is lost work
  const std::vector<JobOutcome> out = RunJobs({MakeJob("run", {"ok"})}, o);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_LT(out[0].wall_s, 60.0);
}

TEST(JobRunner, AJobKilledBySignalIsStartedAgainAndAFailingOneIsReportedWithTheJobsAfterItBlocked) {
  testing::TempDir tmp;
  RunnerOptions o = Options(tmp);
  o.attempts = 2;
  Job crash = MakeJob("crash", {"crash-once", "{dir}"});
  crash.resume_args = crash.args;
  crash.resume_marker = "crashed";
  Job fail = MakeJob("fail", {"fail"});
  Job after = MakeJob("after", {"ok"});
  after.after = {"fail"};
  const std::vector<JobOutcome> out = RunJobs({crash, fail, after}, o);
  EXPECT_EQ(out[0].state, JobState::kRan) << out[0].note;
  EXPECT_EQ(out[1].state, JobState::kFailed);
  EXPECT_NE(out[1].note.find("exit 3 after 2 attempts"), std::string::npos) << out[1].note;
  EXPECT_EQ(out[2].state, JobState::kBlocked);
  EXPECT_FALSE(fs::exists(o.report + "/fail.json")) << "a failed job is not done";
  EXPECT_FALSE(fs::exists(o.report + "/after.json"));
  const std::string csv = ReadTextFile(o.report + "/jobs.csv");
  EXPECT_NE(csv.find(",fail,test,failed,"), std::string::npos) << csv;
}

TEST(JobRunner, ARefusalIsTheResultOfAJobWhoseFailureIsAFinding) {
  testing::TempDir tmp;
  const RunnerOptions o = Options(tmp);
  Job read = MakeJob("read", {"refuse"});
  read.failure_is_result = true;
  const std::vector<JobOutcome> out = RunJobs({read}, o);
  EXPECT_EQ(out[0].state, JobState::kRan);
  const auto j = ReadJsonFile(o.report + "/read.json");
  EXPECT_EQ(j["error"], "imitate: the sequence is impossible");
  EXPECT_EQ(Calls(tmp).size(), 1u) << "not retried";
}

TEST(JobRunner, AJobDoneBeforeWithOtherFlagsIsRefusedWithTheFix) {
  testing::TempDir tmp;
  const RunnerOptions o = Options(tmp);
  RunJobs({MakeJob("x", {"ok", "--steps", "100"})}, o);
  try {
    RunJobs({MakeJob("x", {"ok", "--steps", "200"})}, o);
    FAIL() << "a job with other flags was taken as done";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("other flags"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("another --out"), std::string::npos) << e.what();
  }
}

TEST(JobRunner, AFinishedRunElsewhereIsAdoptedWhenItsConfigAndRevisionMatch) {
  testing::TempDir tmp;
  RunnerOptions o = Options(tmp);
  const std::string src = tmp / "old";
  for (const char* seed : {"0", "1"}) {
    const std::string run = src + "/stack/vlm_seed" + seed;
    fs::create_directories(run + "/checkpoints/round_000001");
    WriteTextFile(run + "/config.json", std::string("{\"policy\": {\"head\": \"grid\"}, \"seed\": ") + seed + "}");
    WriteTextFile(run + "/metrics.csv", "round,env_steps\n0,0\n");
    WriteTextFile(run + ".json", "{\"final\": {}}");
  }
  fs::create_directories(src + "/bin");
  WriteTextFile(src + "/bin/COMMIT", "abc\n");
  auto job = [](const std::string& seed, int want_seed) {
    Job j = MakeJob("explore/grid/stack/vlm_seed" + seed, {"ok"});
    j.expect = {{"policy.head", "grid"}, {"seed", want_seed}};
    return j;
  };
  o.adopt = {ParseAdoptSource("explore/grid=" + src)};
  // seed 0 matches; "seed 1" asks for seed 2, which the run there was not.
  const std::vector<JobOutcome> out = RunJobs({job("0", 0), job("1", 2)}, o);
  EXPECT_EQ(out[0].state, JobState::kAdopted) << out[0].note;
  EXPECT_TRUE(fs::exists(o.report + "/explore/grid/stack/vlm_seed0/metrics.csv"));
  EXPECT_TRUE(fs::exists(o.report + "/explore/grid/stack/vlm_seed0/checkpoints/round_000001")) << "a whole copy";
  EXPECT_EQ(out[1].state, JobState::kRan);
  EXPECT_NE(out[1].note.find("seed is 1, the job's 2"), std::string::npos) << out[1].note;
  EXPECT_EQ(Calls(tmp).size(), 1u) << "only the unmatched job ran";
}

TEST(JobRunner, ARunOfAnotherRevisionIsAdoptedOnlyWhenAskedAndSaysWhichRevision) {
  testing::TempDir tmp;
  RunnerOptions o = Options(tmp);
  const std::string src = tmp / "old";
  fs::create_directories(src + "/r");
  WriteTextFile(src + "/r/config.json", "{\"seed\": 0}");
  WriteTextFile(src + "/r.json", "{}");
  fs::create_directories(src + "/bin");
  WriteTextFile(src + "/bin/COMMIT", "def\ndirty:  M README.md\n");
  EXPECT_EQ(RecordedRevision(src), "def-dirty");
  EXPECT_EQ(RecordedRevision(src + "/r"), "def-dirty") << "the pin of the folder above";
  Job j = MakeJob("r", {"ok"});
  j.expect = {{"seed", 0}};
  o.adopt = {ParseAdoptSource(src)};
  o.report = tmp / "report1";
  std::vector<JobOutcome> out = RunJobs({j}, o);
  EXPECT_EQ(out[0].state, JobState::kRan);
  EXPECT_NE(out[0].note.find("--adopt-any-revision"), std::string::npos) << out[0].note;
  o.report = tmp / "report2";
  o.adopt_any_revision = true;
  out = RunJobs({j}, o);
  EXPECT_EQ(out[0].state, JobState::kAdopted);
  EXPECT_EQ(ReadJsonFile(o.report + "/r.job.json")["revision"], "def-dirty");
}

TEST(JobRunner, ASecondRunnerOnTheSameReportIsRefused) {
  testing::TempDir tmp;
  const RunnerOptions o = Options(tmp);
  fs::create_directories(o.report);
  const int fd = ::open((o.report + "/.reproduce.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  EXPECT_THROW(RunJobs({MakeJob("a", {"ok"})}, o), Error);
  ::close(fd);
}

TEST(JobRunner, AdoptSourcesAreParsedAndAnEmptyPartIsRefused) {
  EXPECT_EQ(ParseAdoptSource("runs/x").prefix, "");
  EXPECT_EQ(ParseAdoptSource("explore/grid/=runs/x").prefix, "explore/grid");
  EXPECT_EQ(ParseAdoptSource("explore/grid=runs/x").dir, "runs/x");
  EXPECT_THROW(ParseAdoptSource("=runs/x"), Error);
  EXPECT_THROW(ParseAdoptSource("explore="), Error);
}

TEST(JobRunner, TheEtaStartsAtTheTablesPaceAndFollowsTheMeasuredOne) {
  // Nothing done yet: the table's cost, two jobs at a time.
  EXPECT_DOUBLE_EQ(RemainingSeconds(0, 36000, 0, 2), 18000);
  // A few seconds in, a resumed run that has logged no work yet: still about the table's pace,
  // where elapsed / done alone would say nothing or days.
  EXPECT_NEAR(RemainingSeconds(1, 36000, 10, 2), 18000, 300);
  // Much done, at half the table's pace: the measured pace is what counts.
  EXPECT_NEAR(RemainingSeconds(18000, 36000, 18000, 2), 18000 * 0.95, 18000 * 0.06);
  // Done is done, whatever the pace.
  EXPECT_DOUBLE_EQ(RemainingSeconds(36000, 36000, 100, 2), 0);
  EXPECT_DOUBLE_EQ(RemainingSeconds(40000, 36000, 100, 2), 0);
}

}  // namespace
}  // namespace lcagent::reproduce
