#include "core/files.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "error_of.h"
#include "temp_dir.h"

namespace lcagent {
namespace {

using ::testing::HasSubstr;
using testing::ErrorOf;
using testing::TempDir;

TEST(FilesTest, WritesTruncatesAndReadsBack) {
  const TempDir dir;
  const std::string path = dir / "text_file.txt";
  WriteTextFile(path, "a longer first text\n");
  WriteTextFile(path, "short\n");
  EXPECT_EQ(ReadTextFile(path), "short\n");
}

TEST(FilesTest, FailuresNameThePath) {
  const TempDir dir;
  EXPECT_THAT(ErrorOf([&] { WriteTextFile(dir.path(), "x"); }), HasSubstr("'" + dir.path() + "'"));
  EXPECT_THAT(ErrorOf([&] { WriteTextFile(dir / "no/such/dir/f.txt", "x"); }),
              HasSubstr("cannot open '" + (dir / "no/such/dir/f.txt") + "' for writing"));
  EXPECT_THAT(ErrorOf([&] { ReadTextFile(dir / "missing.txt"); }), HasSubstr("cannot read '" + (dir / "missing.txt") + "'"));
  EXPECT_THAT(ErrorOf([&] { AppendLine(dir / "no/such/f.csv", "1,2"); }), HasSubstr(dir / "no/such/f.csv"));
}

// A full disk fails at the write or the final flush, not silently.
TEST(FilesTest, AFullDiskIsAnError) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  EXPECT_THAT(ErrorOf([&] { WriteTextFile("/dev/full", std::string(1 << 16, 'x')); }), HasSubstr("'/dev/full'"));
}

TEST(FilesTest, AtomicWritesLeaveNoTemporaryAndReplaceTheFile) {
  const TempDir dir;
  for (Durability d : {Durability::kRename, Durability::kFsync}) {
    const std::string path = dir / "state.json";
    WriteFileAtomically(path, "{\"a\": 1}\n", d);
    WriteFileAtomically(path, "{\"a\": 2}\n", d);
    EXPECT_EQ(ReadJsonFile(path)["a"], 2);
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  }
  // A write that cannot be made leaves the previous file as it was.
  const std::string kept = dir / "kept.txt";
  WriteFileAtomically(kept, "old\n");
  std::filesystem::create_directories(kept + ".tmp");  // the temporary cannot be opened as a file
  EXPECT_THAT(ErrorOf([&] { WriteFileAtomically(kept, "new\n"); }), HasSubstr(kept + ".tmp"));
  EXPECT_EQ(ReadTextFile(kept), "old\n");
}

// Whatever a writer throws, its half-written temporary goes and the file it would replace stays.
TEST(FilesTest, ReplaceFileRemovesTheTemporaryOfAWriterThatThrows) {
  const TempDir dir;
  const std::string path = dir / "policy.safetensors";
  ReplaceFile(path, [](const std::string& tmp) { WriteTextFile(tmp, "v1"); });
  for (Durability d : {Durability::kRename, Durability::kFsync}) {
    EXPECT_THROW(ReplaceFile(path, [](const std::string& tmp) {
                   WriteTextFile(tmp, "half of v2");
                   throw std::runtime_error("not an lcagent::Error");
                 }, d),
                 std::runtime_error);
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
    EXPECT_EQ(ReadTextFile(path), "v1");
  }
  ReplaceFile(path, [](const std::string& tmp) { WriteTextFile(tmp, "v2"); }, Durability::kFsync);
  EXPECT_EQ(ReadTextFile(path), "v2");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(FilesTest, AppendsLinesAndRefusesCorruptJson) {
  const TempDir dir;
  const std::string csv = dir / "metrics.csv";
  AppendLine(csv, "a,b");
  AppendLine(csv, "1,2");
  EXPECT_EQ(ReadTextFile(csv), "a,b\n1,2\n");
  const std::string bad = dir / "bad.json";
  WriteTextFile(bad, "{\"a\": ");
  EXPECT_THAT(ErrorOf([&] { ReadJsonFile(bad); }), HasSubstr(bad + " is not valid JSON"));
}

TEST(FilesTest, PublishSyncsAndRenames) {
  const TempDir dir;
  WriteTextFile(dir / "shard.tmp", "data");
  PublishFile(dir / "shard.tmp", dir / "shard.h5");
  EXPECT_EQ(ReadTextFile(dir / "shard.h5"), "data");
  EXPECT_FALSE(std::filesystem::exists(dir / "shard.tmp"));
  EXPECT_THAT(ErrorOf([&] { PublishFile(dir / "missing.tmp", dir / "x"); }), HasSubstr("missing.tmp"));
  EXPECT_THAT(ErrorOf([&] { SyncDirectory(dir / "no_such_dir"); }), HasSubstr("no_such_dir"));
}

}  // namespace
}  // namespace lcagent
