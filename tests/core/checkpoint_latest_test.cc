// checkpoints/LATEST as resume reads it: the file is outside input (a run directory a user was
// given or that was damaged), and what it names is read and later removed; it must name a
// checkpoint of this run, never a directory outside it.
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/files.h"
#include "core/run_directory.h"
#include "error_of.h"
#include "temp_dir.h"

namespace lcagent {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::ErrorOf;
using testing::TempDir;

// A LATEST of "../.." (or an absolute path) is refused by name, and the next checkpoint's commit
// removes only checkpoints of the run: the directory the bad LATEST named is still there.
TEST(CheckpointLatestTest, ALatestNamingADirectoryOutsideTheRunIsRefusedAndNeverRemoved) {
  const TempDir tmp;
  const RunDirectory dir(tmp / "run", RunKind{"run directory", "lcagent train"});
  dir.Create();
  fs::create_directories(tmp / "precious");
  WriteTextFile(tmp / "precious/keep.txt", "mine");
  fs::create_directories(tmp / "run/checkpoints");
  for (const std::string bad : {"../../precious", "/", "round_1", "round_000001/../../../precious", ""}) {
    WriteTextFile(tmp / "run/checkpoints/LATEST", bad);
    const std::string msg = ErrorOf([&] { dir.LatestCheckpoint(); });
    EXPECT_THAT(msg, HasSubstr("not a checkpoint (round_NNNNNN)")) << bad;
    EXPECT_THAT(msg, HasSubstr("lcagent train --out")) << bad;
  }
  WriteTextFile(tmp / "run/checkpoints/LATEST", "../../precious");
  dir.CommitCheckpoint(1, [](const std::string& d) { WriteTextFile(d + "/state.json", "{}"); });
  EXPECT_TRUE(fs::exists(tmp / "precious/keep.txt"));
  EXPECT_EQ(dir.LatestCheckpoint(), (fs::path(tmp / "run") / "checkpoints" / CheckpointName(1)).string());
  EXPECT_EQ(CheckpointName(1234567), "round_1234567");  // more than six digits is a checkpoint too
  WriteTextFile(tmp / "run/checkpoints/LATEST", CheckpointName(1234567));
  EXPECT_NO_THROW(dir.LatestCheckpoint());
}

}  // namespace
}  // namespace lcagent
