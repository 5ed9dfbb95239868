// The same seed twice gives the same outputs, byte for byte, for every command that trains or
// measures: train, train-skills, curriculum, vlm-train and the sparseness meter. Each runs twice
// with the same arguments and the same output path (the first result moved aside), and every file
// is compared. What may differ, and why, is listed once (IsTimingKey, kNotCompared): wall-clock
// figures, and the run id, which is random on purpose (runs sharing a store must never share one).
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/run_lcagent.h"
#include "io/safetensors.h"
#include "temp_dir.h"

namespace {

namespace fs = std::filesystem;
using lcagent::testing::RunLcagent;
using lcagent::testing::TempDir;

// Files left out: the log has a timestamp and timings on every line; run_id is 64 random bits
// (agent/round_loop: a store's episodes are keyed by it, so two runs must never share one).
const std::set<std::string> kNotCompared = {"lcagent.log", "run_id"};

// A JSON key that holds a wall-clock figure (a duration or a rate), which differs between runs.
bool IsTimingKey(const std::string& k) {
  auto ends = [&](const std::string& s) { return k.size() >= s.size() && k.compare(k.size() - s.size(), s.size(), s) == 0; };
  return k == "seconds" || ends("_s") || ends("_seconds") || k.find("per_second") != std::string::npos;
}

nlohmann::json WithoutTimings(nlohmann::json j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!IsTimingKey(it.key())) out[it.key()] = WithoutTimings(it.value());
    }
    return out;
  }
  if (j.is_array()) {
    for (auto& v : j) v = WithoutTimings(v);
  }
  return j;
}

std::string Bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// A safetensors file as its tensors' bytes and its metadata (JSON values without timings).
std::string SafetensorsContent(const fs::path& p) {
  const std::string bytes = Bytes(p);
  const lcagent::SafetensorsFile f =
      lcagent::ParseSafetensors(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), p.string());
  nlohmann::json meta = nlohmann::json::object();
  for (const auto& [k, v] : f.metadata) {
    const nlohmann::json parsed = nlohmann::json::parse(v, nullptr, /*allow_exceptions=*/false);
    meta[k] = parsed.is_discarded() ? nlohmann::json(v) : WithoutTimings(parsed);
  }
  std::string out = meta.dump() + "\n";
  for (const auto& t : f.tensors) out += t.name + " " + std::to_string(t.shape.size()) + "-d " + std::to_string(t.nbytes()) + " bytes\n";
  return out + std::string(f.data.begin(), f.data.end());
}

// What a file must equal in the other run: timing cells and keys left out, else every byte.
std::string Comparable(const fs::path& p) {
  const std::string ext = p.extension().string();
  if (ext == ".csv") {
    std::string all;
    for (const std::string& row : lcagent::testing::MetricsCurve(p.parent_path().string())) all += row + "\n";
    return all;
  }
  if (ext == ".json") return WithoutTimings(nlohmann::json::parse(Bytes(p))).dump(1);
  if (ext == ".safetensors") return SafetensorsContent(p);
  return Bytes(p);
}

// Every file under `a` and `b` (relative paths), each compared as Comparable says.
void ExpectSameOutputs(const fs::path& a, const fs::path& b) {
  std::set<std::string> names_a, names_b;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (e.is_regular_file()) names_a.insert(fs::relative(e.path(), a).string());
  }
  for (const auto& e : fs::recursive_directory_iterator(b)) {
    if (e.is_regular_file()) names_b.insert(fs::relative(e.path(), b).string());
  }
  EXPECT_EQ(names_a, names_b);
  int compared = 0;
  for (const std::string& name : names_a) {
    if (kNotCompared.count(fs::path(name).filename().string()) || !names_b.count(name)) continue;
    if (fs::path(name).filename() == "metrics.csv") {
      EXPECT_EQ(lcagent::testing::MetricsCurve((a / name).parent_path().string()),
                lcagent::testing::MetricsCurve((b / name).parent_path().string())) << name;
    } else {
      const std::string ca = Comparable(a / name), cb = Comparable(b / name);
      // Not EXPECT_EQ: a binary file's bytes would flood the report.
      EXPECT_TRUE(ca == cb) << name << " differs between two runs of one seed (" << ca.size() << " and " << cb.size()
                            << " comparable bytes)" << (fs::path(name).extension() == ".json" ? "\n" + ca + "\n" + cb : "");
    }
    ++compared;
  }
  EXPECT_GT(compared, 0);
}

// Runs `args` (with OUT for the output path) twice, moving the first result aside; returns the two.
std::pair<fs::path, fs::path> RunTwice(const TempDir& tmp, const std::string& args, const std::string& out_name) {
  const fs::path out = tmp / out_name, first = tmp / ("first_" + out_name);
  std::string cmd = args;
  for (size_t at = cmd.find("OUT"); at != std::string::npos; at = cmd.find("OUT", at)) cmd.replace(at, 3, out.string());
  for (int i = 0; i < 2; ++i) {
    const auto r = RunLcagent(cmd);
    EXPECT_EQ(r.exit_code, 0) << cmd << "\n" << r.out;
    if (i == 0) fs::rename(out, first);
  }
  return {first, out};
}

const char* kSmall = " --rewards oracle --episodes-per-round 20 --eval-episodes 4 --bc-steps 4 --quiet";

TEST(DeterminismCli, TrainTwiceWithOneSeedWritesTheSameRun) {
  const TempDir tmp;
  const auto [a, b] = RunTwice(
      tmp, std::string("train --task 'Stack the red object on the blue object' --steps 600 --seed 3") + kSmall +
               " --out OUT", "run");
  ExpectSameOutputs(a, b);
  EXPECT_TRUE(fs::exists(b / "policy.safetensors"));
}

TEST(DeterminismCli, TrainSkillsTwiceWithOneSeedWritesTheSameSkills) {
  const TempDir tmp;
  const auto [a, b] = RunTwice(tmp, std::string("train-skills --steps 300 --seed 2") + kSmall + " --out OUT", "skills");
  ExpectSameOutputs(a, b);
  EXPECT_TRUE(fs::exists(b / "command.toml"));  // the flags that repeat it (cli/config_file.h)
}

TEST(DeterminismCli, ACurriculumTwiceWithOneSeedWritesTheSameRunsAndStore) {
  const TempDir tmp;
  // The store sits inside the output directory, so it is compared too (its shards are keyed by the
  // random run id: compared for their count, not their names).
  const auto [a, b] = RunTwice(
      tmp, std::string("curriculum --tasks 'Stack the red object on the blue object;Stack the blue object on the green "
                       "object' --steps 300 --seed 3") + kSmall + " --out OUT/runs --store OUT/store", "curriculum");
  ExpectSameOutputs(a / "runs", b / "runs");
  EXPECT_TRUE(fs::exists(b / "runs/command.toml"));
  auto shards = [](const fs::path& d) { return std::distance(fs::directory_iterator(d / "store/shards"), {}); };
  EXPECT_EQ(shards(a), shards(b));
  EXPECT_GT(shards(a), 0);
}

TEST(DeterminismCli, VlmTrainTwiceWithOneSeedWritesTheSameModel) {
  const TempDir tmp;
  ASSERT_EQ(RunLcagent("vlm-data --pairs 100 --seed 1 --quiet --out " + (tmp / "data.h5")).exit_code, 0);
  const auto [a, b] = RunTwice(tmp, "vlm-train --data " + (tmp / "data.h5") +
                                        " --epochs 2 --threads 1 --seed 1 --quiet --out OUT", "vlm");
  ExpectSameOutputs(a, b);
  EXPECT_EQ(Bytes(a / "model.safetensors"), Bytes(b / "model.safetensors"));  // the weights, every byte
  EXPECT_TRUE(fs::exists(b / "command.toml"));
}

TEST(DeterminismCli, TheSparsenessMeterTwiceWithOneSeedGivesTheSameFigures) {
  const TempDir tmp;
  std::vector<nlohmann::json> figures;
  for (int i = 0; i < 2; ++i) {
    const auto r = RunLcagent("sparseness --task 'Grasp the red object' --steps 2000 --seed 4 --threads 2 --json",
                              "", /*merge=*/false);
    ASSERT_EQ(r.exit_code, 0) << r.out;
    figures.push_back(nlohmann::json::parse(r.out));
  }
  EXPECT_GT(figures[0]["successes"].get<int>(), 0);
  EXPECT_EQ(WithoutTimings(figures[0]).dump(1), WithoutTimings(figures[1]).dump(1));
}

}  // namespace
