// A run directory: the names of its files and the mechanics every kind of run shares (task runs,
// skill runs, the runs of a curriculum): the create/resume guard, the run id, metrics.csv (its
// header checked on resume, its rows cut back to the checkpoint's round), checkpoints switched by
// a LATEST file, and files published by rename. Everything survives kill -9: a file is replaced
// whole by a rename, a checkpoint is a directory renamed into place before LATEST names it.
//
//   config.json          the run's settings (the seed included), written once
//   metrics.csv          one row per round (round 0: the untrained policy)
//   policy.safetensors   the latest policy
//   run_id               the id its episodes carry in the lifelong store
//   checkpoints/LATEST   name of the newest complete checkpoint directory (replaced atomically)
//   checkpoints/round_NNNNNN/...
//   extraction.json      with a store and reuse: what round 0 extracted from it
// and per kind: plan.json (task runs), skills.json (skill runs), lcagent.log (the CLI's log).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace lcagent {

// The file names of a run directory, listed once.
namespace run_file {
inline constexpr const char kConfig[] = "config.json";
inline constexpr const char kMetrics[] = "metrics.csv";
inline constexpr const char kPolicy[] = "policy.safetensors";
inline constexpr const char kRunId[] = "run_id";
inline constexpr const char kCheckpoints[] = "checkpoints";
inline constexpr const char kLatest[] = "LATEST";
inline constexpr const char kExtraction[] = "extraction.json";
inline constexpr const char kPlan[] = "plan.json";
inline constexpr const char kSkills[] = "skills.json";
inline constexpr const char kLog[] = "lcagent.log";
// In a checkpoint directory.
inline constexpr const char kTrainer[] = "trainer.safetensors";
inline constexpr const char kBuffer[] = "buffer.safetensors";
inline constexpr const char kState[] = "state.json";
}  // namespace run_file

// How errors name a kind of run directory and the command that starts one.
struct RunKind {
  std::string noun;           // "run directory", "skills directory"
  std::string start_command;  // "lcagent train", "lcagent train-skills"
};

class RunDirectory {
 public:
  RunDirectory(std::string dir, RunKind kind);

  // Throws lcagent::Error unless `dir` is absent or an empty directory (nothing is overwritten):
  // the message says how to continue the run there instead.
  void CheckNew() const;
  // Creates the directory (after CheckNew and whatever must succeed before anything is written).
  void Create() const;
  // Throws lcagent::Error unless the directory holds every file in `required` (config.json when
  // empty): the message names the first missing file and the command that starts such a run.
  void CheckExisting(const std::vector<std::string>& required = {}) const;

  const std::string& dir() const { return dir_; }
  const RunKind& kind() const { return kind_; }
  // DIR/name.
  std::string path(const std::string& name) const;
  bool Has(const std::string& name) const;

  // Writes DIR/name (JSON indented by 2, newline-terminated) or any text, atomically.
  void WriteJson(const std::string& name, const nlohmann::json& j) const;
  void WriteText(const std::string& name, const std::string& text) const;
  nlohmann::json ReadJson(const std::string& name) const;

  // The run id stored in run_id, or "" when the file is absent.
  std::string ReadRunId() const;
  // A run id unique across runs that share a store: the directory's name and 64 random bits.
  std::string NewRunId() const;

  // metrics.csv: a new file with `header` only; one more row.
  void StartMetrics(const std::string& header) const;
  void AppendMetricsRow(const std::string& row) const;
  // How rows written under an older header are read: `accepts` says whether this run can read a
  // file with that header, `rewrite` turns one of its rows into a row under the current header.
  struct MetricsUpgrade {
    std::function<bool(const std::string& old_header)> accepts;
    std::function<std::string(const std::string& old_header, const std::string& old_row)> rewrite;
  };
  // The data rows of metrics.csv up to and including round `round` (the checkpoint's), in order,
  // under `header`. Reading stops at a row that `round_of` rejects (it throws lcagent::Error: a row
  // cut short by a kill) or whose round exceeds `round` (a round lost to a kill); `round_of` gets
  // each row as the file has it, with the file's header. A file under another header that
  // `upgrade` accepts has its kept rows rewritten. Unless `read_only`, the file is rewritten with
  // `header` and the kept rows. Throws lcagent::Error when the file's header is neither `header`
  // nor accepted, or the row of `round` is missing (the directory is corrupt).
  std::vector<std::string> MetricsUpTo(
      int round, const std::string& header,
      const std::function<int(const std::string& file_header, const std::string& row)>& round_of, bool read_only,
      const MetricsUpgrade& upgrade = {}) const;

  // Writes DIR/checkpoints/round_NNNNNN: `fill` writes the files into a temporary directory,
  // which is renamed into place, then LATEST names it (replaced atomically) and the previous one
  // is removed. When `fill` throws (a full disk), the temporary directory is removed and the
  // previous checkpoint stays the latest.
  void CommitCheckpoint(int round, const std::function<void(const std::string& tmp_dir)>& fill) const;
  // DIR/checkpoints/<LATEST>, or "" when no checkpoint was committed yet.
  std::string LatestCheckpoint() const;

  // Replaces DIR/name by what `write` writes to the temporary path it is given (then renamed); when
  // `write` throws, the temporary is removed and DIR/name stays as it was.
  void Publish(const std::string& name, const std::function<void(const std::string& tmp_path)>& write) const;

 private:
  std::string dir_;
  RunKind kind_;
};

// "round_000012".
std::string CheckpointName(int round);

// A CSV cell of a number: 6 significant digits, "nan" for NaN.
std::string CsvNumber(double v);
// The cells of one CSV line (no quoting: lcagent's CSV cells are numbers and slugs).
std::vector<std::string> SplitCsvLine(const std::string& line);

}  // namespace lcagent
