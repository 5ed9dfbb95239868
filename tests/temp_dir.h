// Test helper shared by every test binary: a fresh directory for one test, removed when it goes
// out of scope. It lies under the test runner's temporary directory and is named after the test,
// the process id and a counter, so two suites at once (ctest -j, two checkouts, a sanitizer build
// beside the plain one) never share one.
#pragma once

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <system_error>

#include <gtest/gtest.h>

namespace lcagent::testing {

class TempDir {
 public:
  // `tag` tells apart several directories of one test.
  explicit TempDir(const std::string& tag = "") {
    static std::atomic<int> counter{0};
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "lcagent_test";
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    if (!tag.empty()) name += "_" + tag;
    name += "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
    path_ = (std::filesystem::path(::testing::TempDir()) / name).string();
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;  // a test that failed half-way may leave anything: remove what can be removed
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  // path()/name.
  std::string operator/(const std::string& name) const { return (std::filesystem::path(path_) / name).string(); }

 private:
  std::string path_;
};

}  // namespace lcagent::testing
