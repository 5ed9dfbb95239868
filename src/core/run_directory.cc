#include "core/run_directory.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/files.h"
#include "core/text.h"

namespace lcagent {

namespace fs = std::filesystem;

namespace {

// Whether `name` is what CheckpointName writes ("round_" and at least six digits). LATEST is read
// from a run directory a user may have been given: a name like "../.." or "/" would otherwise
// make resume read, and the next checkpoint remove_all, a directory outside the run.
bool IsCheckpointName(const std::string& name) {
  const std::string prefix = "round_";
  if (name.size() < prefix.size() + 6 || name.compare(0, prefix.size(), prefix) != 0) return false;
  return name.find_first_not_of("0123456789", prefix.size()) == std::string::npos;
}

}  // namespace

RunDirectory::RunDirectory(std::string dir, RunKind kind) : dir_(std::move(dir)), kind_(std::move(kind)) {}

void RunDirectory::CheckNew() const {
  if (fs::exists(dir_) && !(fs::is_directory(dir_) && fs::is_empty(dir_))) {
    throw Error(kind_.noun + " " + dir_ + " already exists; continue it with --resume " + dir_ +
                " or choose another --out (nothing was overwritten)");
  }
}

void RunDirectory::Create() const { fs::create_directories(dir_); }

void RunDirectory::CheckExisting(const std::vector<std::string>& required) const {
  const std::vector<std::string> files = required.empty() ? std::vector<std::string>{run_file::kConfig} : required;
  for (const std::string& f : files) {
    if (!Has(f)) {
      throw Error(dir_ + " is not a " + kind_.noun + " (no " + f + "); start one with " + kind_.start_command +
                  " --out " + dir_);
    }
  }
}

std::string RunDirectory::path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

bool RunDirectory::Has(const std::string& name) const { return fs::exists(path(name)); }

void RunDirectory::WriteJson(const std::string& name, const nlohmann::json& j) const { WriteText(name, j.dump(2) + "\n"); }

void RunDirectory::WriteText(const std::string& name, const std::string& text) const {
  WriteFileAtomically(path(name), text);
}

nlohmann::json RunDirectory::ReadJson(const std::string& name) const { return ReadJsonFile(path(name)); }

std::string RunDirectory::ReadRunId() const { return Has(run_file::kRunId) ? Trim(ReadTextFile(path(run_file::kRunId))) : ""; }

std::string RunDirectory::NewRunId() const {
  std::random_device device;
  char suffix[17];
  std::snprintf(suffix, sizeof suffix, "%08x%08x", device(), device());
  return fs::path(dir_).filename().string() + "-" + suffix;
}

void RunDirectory::StartMetrics(const std::string& header) const { WriteText(run_file::kMetrics, header + "\n"); }

void RunDirectory::AppendMetricsRow(const std::string& row) const { AppendLine(path(run_file::kMetrics), row); }

std::vector<std::string> RunDirectory::MetricsUpTo(
    int round, const std::string& header,
    const std::function<int(const std::string& file_header, const std::string& row)>& round_of, bool read_only,
    const MetricsUpgrade& upgrade) const {
  const std::string file = path(run_file::kMetrics);
  std::stringstream lines(Has(run_file::kMetrics) ? ReadTextFile(file) : "");
  std::string file_header;
  std::getline(lines, file_header);
  const bool upgrading =
      file_header != header && !file_header.empty() && upgrade.accepts && upgrade.accepts(file_header);
  if (file_header != header && !upgrading) {
    throw Error(file + " has another header than this run's (" +
                (file_header.empty() ? "none" : "'" + file_header + "'") + "); the " + kind_.noun + " is corrupt");
  }
  std::vector<std::string> kept;
  bool has_round = false;
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    int r = 0;
    try {
      r = round_of(file_header, line);
    } catch (const Error&) {
      break;  // a row cut short by the kill
    }
    if (r > round) break;
    kept.push_back(upgrading ? upgrade.rewrite(file_header, line) : line);
    has_round = r == round;
  }
  if (!has_round) {
    throw Error(file + " lacks the row of round " + std::to_string(round) + " that the checkpoint " +
                LatestCheckpoint() + " holds; the " + kind_.noun + " is corrupt");
  }
  if (!read_only) {
    std::string text = header + "\n";
    for (const std::string& k : kept) text += k + "\n";
    WriteText(run_file::kMetrics, text);
  }
  return kept;
}

void RunDirectory::CommitCheckpoint(int round, const std::function<void(const std::string&)>& fill) const {
  const fs::path ckpts = fs::path(dir_) / run_file::kCheckpoints;
  const std::string name = CheckpointName(round);
  const fs::path tmp = ckpts / (name + ".tmp");
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  try {
    fill(tmp.string());
  } catch (...) {
    // A full disk mid-checkpoint: the half-filled directory goes, LATEST still names the last one.
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
  fs::remove_all(ckpts / name);
  fs::rename(tmp, ckpts / name);
  const fs::path latest = ckpts / run_file::kLatest;
  const std::string previous = fs::exists(latest) ? ReadTextFile(latest.string()) : "";
  WriteFileAtomically(latest.string(), name);
  // Only a checkpoint of this run is removed, never what a damaged LATEST happens to name.
  if (IsCheckpointName(previous) && previous != name) fs::remove_all(ckpts / previous);
}

std::string RunDirectory::LatestCheckpoint() const {
  const fs::path ckpts = fs::path(dir_) / run_file::kCheckpoints;
  const fs::path latest = ckpts / run_file::kLatest;
  if (!fs::exists(latest)) return "";
  const std::string name = ReadTextFile(latest.string());
  if (!IsCheckpointName(name)) {
    throw Error(latest.string() + " names '" + name.substr(0, 80) + "', not a checkpoint (round_NNNNNN); the " +
                kind_.noun + " is corrupt: start afresh with " + kind_.start_command + " --out NEW_DIR");
  }
  return (ckpts / name).string();
}

void RunDirectory::Publish(const std::string& name, const std::function<void(const std::string&)>& write) const {
  ReplaceFile(path(name), write);
}

std::string CheckpointName(int round) {
  std::ostringstream s;
  s << "round_" << std::setw(6) << std::setfill('0') << round;
  return s.str();
}

std::string CsvNumber(double v) {
  if (std::isnan(v)) return "nan";
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

}  // namespace lcagent
