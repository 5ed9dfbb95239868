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

// "ETA 3m 12s": the time left when `done` of `total` units took `elapsed_s` at a steady rate;
// "" until some work is done or when it is complete. A resumed run counts only this session's
// units in `done` (and their time).
std::string EtaText(double done, double total, double elapsed_s);
// " (ETA 3m 12s)", or "" when EtaText is: for "745/2,000 env steps (ETA 12s)".
std::string EtaSuffix(double done, double total, double elapsed_s);
// "45s", "3m 12s", "2h 05m".
std::string DurationText(double seconds);

}  // namespace lcagent
