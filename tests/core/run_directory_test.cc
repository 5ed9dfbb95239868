#include "core/run_directory.h"

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/files.h"
#include "error_of.h"
#include "file_size_limit.h"
#include "temp_dir.h"

namespace lcagent {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::ErrorOf;
using testing::TempDir;

const RunKind kKind{"run directory", "lcagent train"};

int RoundOf(const std::string& /*file_header*/, const std::string& row) {
  const auto cells = SplitCsvLine(row);
  if (cells.size() != 2) throw Error("bad row");
  return std::stoi(cells[0]);
}

TEST(RunDirectoryTest, CreateGuardRefusesAnythingButAnEmptyDirectory) {
  const TempDir tmp;
  const RunDirectory fresh(tmp / "run", kKind);
  fresh.CheckNew();  // absent
  fresh.Create();
  fresh.CheckNew();  // empty
  fresh.WriteText(run_file::kConfig, "{}\n");
  EXPECT_THAT(ErrorOf([&] { fresh.CheckNew(); }),
              HasSubstr("run directory " + (tmp / "run") + " already exists; continue it with --resume"));
  EXPECT_EQ(ReadTextFile(tmp / "run/config.json"), "{}\n");  // nothing overwritten
  fresh.CheckExisting();
  const RunDirectory other(tmp / "other", {"skills directory", "lcagent train-skills"});
  other.Create();
  EXPECT_THAT(ErrorOf([&] { other.CheckExisting({run_file::kConfig, run_file::kSkills}); }),
              HasSubstr("is not a skills directory (no config.json); start one with lcagent train-skills --out"));
}

TEST(RunDirectoryTest, RunIdsAreReadBackAndNewOnesDiffer) {
  const TempDir tmp;
  const RunDirectory dir(tmp / "stack_seed0", kKind);
  dir.Create();
  EXPECT_EQ(dir.ReadRunId(), "");
  const std::string a = dir.NewRunId(), b = dir.NewRunId();
  EXPECT_NE(a, b);
  EXPECT_THAT(a, ::testing::StartsWith("stack_seed0-"));
  dir.WriteText(run_file::kRunId, a + "\n");
  EXPECT_EQ(dir.ReadRunId(), a);
}

TEST(RunDirectoryTest, MetricsAreCutBackToTheCheckpointsRound) {
  const TempDir tmp;
  const RunDirectory dir(tmp / "run", kKind);
  dir.Create();
  dir.StartMetrics("round,x");
  for (int r = 0; r < 4; ++r) dir.AppendMetricsRow(std::to_string(r) + "," + std::to_string(10 * r));
  EXPECT_THAT(dir.MetricsUpTo(2, "round,x", RoundOf, /*read_only=*/true), ElementsAre("0,0", "1,10", "2,20"));
  EXPECT_EQ(ReadTextFile(dir.path(run_file::kMetrics)), "round,x\n0,0\n1,10\n2,20\n3,30\n");  // read-only: kept
  EXPECT_THAT(dir.MetricsUpTo(2, "round,x", RoundOf, false), ElementsAre("0,0", "1,10", "2,20"));
  EXPECT_EQ(ReadTextFile(dir.path(run_file::kMetrics)), "round,x\n0,0\n1,10\n2,20\n");
  // A row cut short by a kill ends the rows.
  AppendLine(dir.path(run_file::kMetrics), "3");
  EXPECT_THAT(dir.MetricsUpTo(2, "round,x", RoundOf, false), ElementsAre("0,0", "1,10", "2,20"));
  EXPECT_THAT(ErrorOf([&] { dir.MetricsUpTo(5, "round,x", RoundOf, true); }), HasSubstr("lacks the row of round 5"));
  EXPECT_THAT(ErrorOf([&] { dir.MetricsUpTo(2, "round,y", RoundOf, true); }),
              HasSubstr("has another header than this run's ('round,x')"));
  // An older header that the upgrade accepts: its kept rows rewritten, the file under the new header.
  RunDirectory::MetricsUpgrade upgrade;
  upgrade.accepts = [](const std::string& old) { return old == "round,x"; };
  upgrade.rewrite = [](const std::string& old, const std::string& row) {
    EXPECT_EQ(old, "round,x");
    return row + ",nan";
  };
  std::vector<std::string> headers_seen;
  const auto round_of = [&](const std::string& file_header, const std::string& row) {
    headers_seen.push_back(file_header);
    return RoundOf(file_header, row);
  };
  EXPECT_THAT(dir.MetricsUpTo(1, "round,x,y", round_of, false, upgrade), ElementsAre("0,0,nan", "1,10,nan"));
  EXPECT_THAT(headers_seen, ::testing::Each("round,x"));
  EXPECT_EQ(ReadTextFile(dir.path(run_file::kMetrics)), "round,x,y\n0,0,nan\n1,10,nan\n");
  EXPECT_THAT(ErrorOf([&] { dir.MetricsUpTo(1, "round,z", RoundOf, true, upgrade); }),
              HasSubstr("has another header than this run's ('round,x,y')"));
}

TEST(RunDirectoryTest, CheckpointsSwitchByLatestAndThePreviousGoes) {
  const TempDir tmp;
  const RunDirectory dir(tmp / "run", kKind);
  dir.Create();
  EXPECT_EQ(dir.LatestCheckpoint(), "");
  dir.CommitCheckpoint(1, [](const std::string& d) { WriteTextFile(d + "/state.json", "{\"round\": 1}"); });
  dir.CommitCheckpoint(2, [](const std::string& d) { WriteTextFile(d + "/state.json", "{\"round\": 2}"); });
  EXPECT_EQ(dir.LatestCheckpoint(), (fs::path(tmp / "run") / "checkpoints" / CheckpointName(2)).string());
  EXPECT_EQ(ReadJsonFile(dir.LatestCheckpoint() + "/state.json")["round"], 2);
  EXPECT_FALSE(fs::exists(tmp / ("run/checkpoints/" + CheckpointName(1))));
  // A fill that throws leaves the committed checkpoint in place.
  EXPECT_THROW(dir.CommitCheckpoint(3, [](const std::string&) { throw Error("disk full"); }), Error);
  EXPECT_EQ(ReadJsonFile(dir.LatestCheckpoint() + "/state.json")["round"], 2);
  EXPECT_FALSE(fs::exists(tmp / ("run/checkpoints/" + CheckpointName(3) + ".tmp")));
}

// A real failed write (the file size limit standing in for a full disk) while checkpointing and
// while publishing: the error names the file and the reason, the previous checkpoint and the
// previous published file are intact, and nothing half-written is left under any name.
TEST(RunDirectoryTest, AFullDiskLeavesThePreviousCheckpointAndFile) {
  const TempDir tmp;
  const RunDirectory dir(tmp / "run", kKind);
  dir.Create();
  dir.CommitCheckpoint(1, [](const std::string& d) { WriteTextFile(d + "/state.json", "{\"round\": 1}"); });
  dir.Publish(run_file::kPolicy, [](const std::string& p) { WriteTextFile(p, "v1"); });
  const std::string big(100000, 'x');
  const std::string ckpt_msg = testing::ErrorUnderFileSizeLimit(10000, [&] {
    dir.CommitCheckpoint(2, [&](const std::string& d) { WriteTextFile(d + "/buffer.safetensors", big); });
  });
  EXPECT_THAT(ckpt_msg, HasSubstr(CheckpointName(2) + ".tmp/buffer.safetensors"));
  EXPECT_THAT(ckpt_msg, HasSubstr("File too large"));
  EXPECT_EQ(ReadJsonFile(dir.LatestCheckpoint() + "/state.json")["round"], 1);
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(tmp / "run/checkpoints")) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_THAT(left, ElementsAre("LATEST", CheckpointName(1)));
  const std::string publish_msg = testing::ErrorUnderFileSizeLimit(10000, [&] {
    dir.Publish(run_file::kPolicy, [&](const std::string& p) { WriteTextFile(p, big); });
  });
  EXPECT_THAT(publish_msg, HasSubstr(std::string(run_file::kPolicy) + ".tmp"));
  EXPECT_EQ(ReadTextFile(dir.path(run_file::kPolicy)), "v1");
  EXPECT_FALSE(fs::exists(dir.path(run_file::kPolicy) + ".tmp"));
}

TEST(RunDirectoryTest, PublishReplacesTheFileWhole) {
  const TempDir tmp;
  const RunDirectory dir(tmp / "run", kKind);
  dir.Create();
  dir.Publish(run_file::kPolicy, [](const std::string& p) { WriteTextFile(p, "v1"); });
  dir.Publish(run_file::kPolicy, [](const std::string& p) { WriteTextFile(p, "v2"); });
  EXPECT_EQ(ReadTextFile(dir.path(run_file::kPolicy)), "v2");
  EXPECT_FALSE(fs::exists(dir.path(run_file::kPolicy) + ".tmp"));
}

TEST(CsvTest, NumbersAndCells) {
  EXPECT_EQ(CsvNumber(0.123456789), "0.123457");
  EXPECT_EQ(CsvNumber(std::nan("")), "nan");
  EXPECT_EQ(CsvNumber(7846), "7846");
  EXPECT_THAT(SplitCsvLine("1,nan,0.5"), ElementsAre("1", "nan", "0.5"));
  EXPECT_THAT(SplitCsvLine("1,,"), ElementsAre("1", "", ""));
}

}  // namespace
}  // namespace lcagent
