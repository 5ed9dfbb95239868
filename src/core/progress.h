// A live progress line on stderr: rewritten in place on a terminal, printed every few seconds
// otherwise (logs, CI), so long work always shows it is alive.
#pragma once

#include <chrono>
#include <string>

namespace lcagent {

// Progress reporter for one long task.
class ProgressLine {
 public:
  // `label` prefixes every line; `enabled` false silences it (e.g. --quiet).
  explicit ProgressLine(std::string label, bool enabled = true);
  ~ProgressLine();
  // Shows `status` (rate-limited); `force` prints regardless of the rate limit.
  void Update(const std::string& status, bool force = false);
  // Ends the line (prints the last status and a newline).
  void Finish(const std::string& status);
  // Seconds since construction.
  double Elapsed() const;

 private:
  std::string label_;
  bool enabled_;
  bool tty_;
  bool open_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace lcagent
