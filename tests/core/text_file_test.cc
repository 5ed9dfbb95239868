#include "core/text_file.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "error_of.h"

namespace lcagent {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / (name + "_" + std::to_string(::getpid()))).string();
}

TEST(TextFileTest, WritesAndTruncates) {
  const std::string path = TempPath("text_file.txt");
  WriteTextFile(path, "a longer first text\n");
  WriteTextFile(path, "short\n");
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "short\n");
}

TEST(TextFileTest, FailuresNameThePath) {
  const std::string dir = TempPath("text_file_dir");
  std::filesystem::create_directories(dir);
  EXPECT_THAT(testing::ErrorOf([&] { WriteTextFile(dir, "x"); }), ::testing::HasSubstr("'" + dir + "'"));
  EXPECT_THAT(testing::ErrorOf([&] { WriteTextFile(dir + "/no/such/dir/f.txt", "x"); }),
              ::testing::HasSubstr("cannot open '" + dir + "/no/such/dir/f.txt' for writing"));
}

// A full disk fails at the write or the final flush, not silently.
TEST(TextFileTest, AFullDiskIsAnError) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  EXPECT_THAT(testing::ErrorOf([&] { WriteTextFile("/dev/full", std::string(1 << 16, 'x')); }),
              ::testing::HasSubstr("'/dev/full'"));
}

}  // namespace
}  // namespace lcagent
