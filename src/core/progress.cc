#include "core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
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

std::string DurationText(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%lds", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%ldm %02lds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ldh %02ldm", s / 3600, (s % 3600) / 60);
  }
  return buf;
}

std::string EtaText(double done, double total, double elapsed_s) {
  if (!(done > 0) || !(total > done) || !(elapsed_s >= 0)) return "";
  return "ETA " + DurationText(elapsed_s * (total - done) / done);
}

std::string EtaSuffix(double done, double total, double elapsed_s) {
  const std::string eta = EtaText(done, total, elapsed_s);
  return eta.empty() ? "" : " (" + eta + ")";
}

}  // namespace lcagent
