// The paper's VLM data-size study (appendix "Finetuning CLIP on in-domain Data"): precision and
// recall at gamma on a fixed held-out set against the number of training pairs.
//
// The study directory (VlmStudyConfig::out):
//   heldout_<H>.h5            H renders (heldout_seed), never trained on; reused when its
//                             attributes and row count match, rendered otherwise
//   train_<max>.h5            max(sizes) renders (seed); size N trains on the first N
//   model_<N>/                the model (vlm-train's layout), metrics.json, checkpoint/
//   study.csv                 one row per size: epochs, samples seen, pooled P/R, counts, times
//   study_per_caption.csv     per size and caption: tp, fp, fn, tn, precision, recall
//   config.json               the settings and the derived epochs per size
// The figure is drawn from study.csv by scripts/plot_vlm_study.py (matplotlib; StudyPlotCommand),
// so the library carries no plotting code. Each size trains for max(min_epochs, ceil(min_samples
// / N)) epochs, so small sets are not starved of gradient steps. The CSVs are rewritten after
// every size. `resume` continues an interrupted study: finished sizes are read back, a partly
// trained one continues from its checkpoint (same weights as an uninterrupted run at the same
// torch thread count).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vlm/detection_metrics.h"
#include "vlm/model_spec.h"

namespace lcagent::vlm {

// The study's settings (the defaults are the README's study).
struct VlmStudyConfig {
  std::vector<int64_t> sizes = {100, 300, 1000, 3000, 10000};  // training set sizes (sorted and deduplicated here)
  int64_t heldout = 2000;     // held-out renders
  std::string out;            // the study directory (created)
  uint64_t seed = 7;          // seed of the training renders
  uint64_t heldout_seed = 101;  // seed of the held-out renders (must differ from seed)
  uint64_t train_seed = 0;    // seed of the weights and the shuffling
  int min_epochs = 40;        // epochs at least, per size
  int64_t min_samples = 40000;  // training samples seen at least, per size
  int evals = 4;              // held-out evaluations per size (the last epoch always)
  int threads = 0;            // renderers (0: all cores); recorded in config.json, the caller sets torch's threads
  double gamma = 0.8;         // cosine threshold
  bool resume = false;        // continue an interrupted study in `out` (same settings)
  ModelSpec model;            // the model trained at every size
  bool progress = true;       // the renderer's and the trainer's progress lines on stderr
};

// One size's outcome: a row of study.csv plus the per-caption counts.
struct VlmStudyRow {
  int64_t size = 0;
  int epochs = 0;
  int64_t samples_seen = 0;
  DetectionMetrics heldout;
  int64_t heldout_samples = 0;
  double train_samples_per_s = 0.0;
  double train_seconds = 0.0;  // pure training time (no evaluation), over all resumptions
  double wall_seconds = 0.0;   // wall time of training and evaluation in the invocation that trained it
};

// What RunVlmStudy returns.
struct VlmStudyResult {
  std::vector<VlmStudyRow> rows;      // one per size, ascending
  std::vector<std::string> captions;  // names of every row's per-caption counts
  int64_t heldout_samples = 0;
  std::string csv_path, per_caption_csv_path;
};

// Receives the study's progress messages (one line each, no newline).
using StudyLog = std::function<void(const std::string&)>;

// Epochs a size trains for: max(min_epochs, ceil(min_samples / size)).
int StudyEpochs(const VlmStudyConfig& config, int64_t size);

// The settings a resumed study must share with the one in its directory (config.json's keys).
nlohmann::json StudySettingsJson(const VlmStudyConfig& config);

// Throws lcagent::Error naming the first key of `now` that `before` (config.json read from
// `source`) lacks or holds otherwise; model keys absent from `before` (studies from before the
// image-tower settings existed) count as ModelSpec's defaults.
void CheckStudyResumable(const nlohmann::json& before, const nlohmann::json& now, const std::string& source);

// A row as metrics.json holds it (and the CLI's --json output) and back.
nlohmann::json StudyRowToJson(const VlmStudyRow& row, const std::vector<std::string>& captions);
VlmStudyRow StudyRowFromJson(const nlohmann::json& j);

// The command that draws the study's figure from `dir`/study.csv into `dir`/study.png (run from
// the repository root; needs matplotlib).
std::string StudyPlotCommand(const std::string& dir);

// Runs the study (layout above): renders or reuses the data, trains and evaluates every size,
// writes the CSVs after each. Throws lcagent::Error on bad settings (no sizes, a size <= 0, equal
// seeds), a resume with other settings, or any data, training or file error.
VlmStudyResult RunVlmStudy(const VlmStudyConfig& config, const StudyLog& log);

}  // namespace lcagent::vlm
