#include "agent/run_files.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace lcagent::agent {

namespace fs = std::filesystem;

void WriteFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    f.flush();
    if (!f) throw Error("cannot write " + tmp);
  }
  fs::rename(tmp, path);
}

std::string ReadWholeFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot read " + path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

nlohmann::json ReadJsonFile(const std::string& path) {
  try {
    return nlohmann::json::parse(ReadWholeFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + " is not valid JSON (" + e.what() + "); the file is corrupt");
  }
}

std::string CheckpointName(int round) {
  std::ostringstream s;
  s << "round_" << std::setw(6) << std::setfill('0') << round;
  return s.str();
}

void CommitCheckpoint(const std::string& run_dir, int round, const std::function<void(const std::string&)>& fill) {
  const fs::path ckpts = fs::path(run_dir) / "checkpoints";
  const std::string name = CheckpointName(round);
  const fs::path tmp = ckpts / (name + ".tmp");
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  fill(tmp.string());
  fs::remove_all(ckpts / name);
  fs::rename(tmp, ckpts / name);
  const fs::path latest = ckpts / "LATEST";
  const std::string previous = fs::exists(latest) ? ReadWholeFile(latest.string()) : "";
  WriteFileAtomically(latest.string(), name);
  if (!previous.empty() && previous != name) fs::remove_all(ckpts / previous);
}

std::string LatestCheckpoint(const std::string& run_dir) {
  const fs::path latest = fs::path(run_dir) / "checkpoints" / "LATEST";
  if (!fs::exists(latest)) return "";
  return (fs::path(run_dir) / "checkpoints" / ReadWholeFile(latest.string())).string();
}

std::string NewRunId(const std::string& run_dir) {
  std::random_device device;
  char suffix[17];
  std::snprintf(suffix, sizeof suffix, "%08x%08x", device(), device());
  return fs::path(run_dir).filename().string() + "-" + suffix;
}

std::string CsvNumber(double v) {
  if (std::isnan(v)) return "nan";
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

void AppendLine(const std::string& path, const std::string& line) {
  std::ofstream f(path, std::ios::app);
  f << line << "\n";
  f.flush();
  if (!f) throw Error("cannot append to " + path);
}

}  // namespace lcagent::agent
