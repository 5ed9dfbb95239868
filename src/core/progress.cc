#include "core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace lcagent {

ProgressLine::ProgressLine(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled), tty_(isatty(fileno(stderr))),
      start_(std::chrono::steady_clock::now()), last_(start_ - std::chrono::hours(1)) {}

ProgressLine::~ProgressLine() {
  if (open_) std::fputc('\n', stderr);
}

void ProgressLine::Update(const std::string& status, bool force) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const auto min_gap = tty_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(5000);
  if (!force && now - last_ < min_gap) return;
  last_ = now;
  if (tty_) {
    std::fprintf(stderr, "\r\033[K%s: %s", label_.c_str(), status.c_str());
    open_ = true;
  } else {
    std::fprintf(stderr, "%s: %s\n", label_.c_str(), status.c_str());
  }
  std::fflush(stderr);
}

void ProgressLine::Finish(const std::string& status) {
  if (!enabled_) return;
  if (tty_) {
    std::fprintf(stderr, "\r\033[K%s: %s\n", label_.c_str(), status.c_str());
  } else {
    std::fprintf(stderr, "%s: %s\n", label_.c_str(), status.c_str());
  }
  open_ = false;
  std::fflush(stderr);
}

double ProgressLine::Elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

}  // namespace lcagent
