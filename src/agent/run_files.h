// The files of a run directory that survive kill -9: whole-file writes by rename, checkpoints as
// directories switched by a LATEST file. Shared by the task runs (collect_infer.h) and the skill
// runs (skill_run.h).
#pragma once

#include <functional>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace lcagent::agent {

// Writes a file via a temporary and a rename, so a reader (or a resume) never sees half of it.
void WriteFileAtomically(const std::string& path, const std::string& text);
// The whole file; throws lcagent::Error naming the path when it cannot be read.
std::string ReadWholeFile(const std::string& path);
// The file parsed as JSON; throws lcagent::Error naming the file when it is not valid JSON.
nlohmann::json ReadJsonFile(const std::string& path);

// "round_000012".
std::string CheckpointName(int round);
// Writes RUN/checkpoints/round_NNNNNN: `fill` writes the files into a temporary directory, which
// is renamed into place, then LATEST names it (replaced atomically) and the previous one is removed.
void CommitCheckpoint(const std::string& run_dir, int round, const std::function<void(const std::string& tmp_dir)>& fill);
// RUN/checkpoints/<LATEST>, or "" when no checkpoint was committed yet.
std::string LatestCheckpoint(const std::string& run_dir);

// A run's id in the lifelong store, unique across runs that share one: the directory's name and 64
// random bits.
std::string NewRunId(const std::string& run_dir);

// A metrics.csv cell: 6 significant digits, "nan" for NaN.
std::string CsvNumber(double v);

// Appends one line to a file (metrics.csv); throws lcagent::Error naming it on failure.
void AppendLine(const std::string& path, const std::string& line);

}  // namespace lcagent::agent
