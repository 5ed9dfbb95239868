#include "vlm/vlm_study.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <torch/torch.h>

#include "core/error.h"
#include "core/files.h"
#include "vlm/detector.h"
#include "vlm/render_dataset.h"
#include "vlm/trainer.h"
#include "vlm/vlm_dataset.h"

namespace lcagent::vlm {
namespace {

// Reads a JSON file, or a non-object (discarded value) when it is missing or not JSON.
nlohmann::json ReadJsonOrNothing(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in, nullptr, false);
}

std::string StudyCsv(const std::vector<VlmStudyRow>& rows) {
  std::ostringstream csv;
  csv << "size,epochs,samples_seen,precision,recall,tp,fp,fn,tn,heldout_samples,train_samples_per_s,train_seconds,"
         "wall_seconds\n";
  for (const VlmStudyRow& r : rows) {
    csv << fmt::format("{},{},{},{:.4f},{:.4f},{},{},{},{},{},{:.1f},{:.1f},{:.1f}\n", r.size, r.epochs, r.samples_seen,
                       r.heldout.Precision(), r.heldout.Recall(), r.heldout.tp, r.heldout.fp, r.heldout.fn,
                       r.heldout.tn, r.heldout_samples, r.train_samples_per_s, r.train_seconds, r.wall_seconds);
  }
  return csv.str();
}

std::string PerCaptionCsv(const std::vector<VlmStudyRow>& rows, const std::vector<std::string>& captions) {
  std::ostringstream per;
  per << "size,caption,tp,fp,fn,tn,precision,recall\n";
  for (const VlmStudyRow& r : rows) {
    for (std::size_t j = 0; j < r.heldout.per_caption.size(); ++j) {
      const ConfusionCounts& c = r.heldout.per_caption[j];
      per << fmt::format("{},\"{}\",{},{},{},{},{:.4f},{:.4f}\n", r.size, captions.at(j), c[0], c[1], c[2], c[3],
                         PrecisionOf(c[0], c[1]), RecallOf(c[0], c[2]));
    }
  }
  return per.str();
}

// Reuses `path` when it holds exactly `spec`'s renders, renders it otherwise.
void EnsureDataset(const std::string& path, const VlmDataSpec& spec, const char* what, const StudyLog& log) {
  std::string why;
  if (VlmDatasetMatches(path, spec, &why)) {
    log(fmt::format("reusing {} set {} ({} renders, seed {})", what, path, spec.pairs, spec.seed));
    return;
  }
  log(fmt::format("rendering {} set {} ({} renders, seed {}; {})", what, path, spec.pairs, spec.seed, why));
  RenderVlmDataset(path, spec);
}

// Trains and evaluates one size (resuming from its checkpoint when `resume`), saves its model and
// metrics.json.
VlmStudyRow TrainSize(const VlmStudyConfig& cfg, int64_t n, const VlmDataset& train, const std::string& train_path,
                      const VlmDataset& heldout, const std::string& model_dir, TrainConfig tc) {
  const VlmDataset subset = train.First(n);
  if (subset.size() != n) {
    throw Error(train_path + " has " + std::to_string(train.size()) + " renders, fewer than " + std::to_string(n));
  }
  torch::manual_seed(cfg.train_seed);
  const BuiltModel built = BuildModel(cfg.model, subset, cfg.gamma, /*load_weights=*/tc.resume_from.empty());
  ClipModel model = built.model;
  const auto t0 = std::chrono::steady_clock::now();
  const TrainResult r = TrainVlm(model, *built.tokenizer, subset, &heldout, tc);
  VlmStudyRow row;
  row.size = n;
  row.epochs = r.epochs_done;
  row.samples_seen = int64_t(r.epochs_done) * n;
  row.heldout = r.heldout;
  row.heldout_samples = r.heldout_samples;
  row.train_samples_per_s = r.samples_per_second;
  row.train_seconds = r.samples_per_second > 0 ? double(row.samples_seen) / r.samples_per_second : 0.0;
  row.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  SaveModelDir(model_dir, model, *built.tokenizer);
  nlohmann::json m = StudyRowToJson(row, train.captions);
  m["complete"] = true;
  m["resumed_from_epoch"] = r.resumed_from_epoch;
  WriteTextFile(model_dir + "/metrics.json", m.dump(1) + "\n");
  return row;
}

}  // namespace

int StudyEpochs(const VlmStudyConfig& config, int64_t size) {
  return static_cast<int>(std::max<int64_t>(config.min_epochs, (config.min_samples + size - 1) / size));
}

nlohmann::json StudySettingsJson(const VlmStudyConfig& c) {
  std::vector<int64_t> sizes = c.sizes;
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  nlohmann::json j = {{"sizes", sizes},
                      {"heldout", c.heldout},
                      {"seed", c.seed},
                      {"heldout_seed", c.heldout_seed},
                      {"train_seed", c.train_seed},
                      {"min_epochs", c.min_epochs},
                      {"min_samples", c.min_samples},
                      {"evals", c.evals},
                      {"gamma", c.gamma}};
  j.update(c.model.ToJson());
  return j;
}

void CheckStudyResumable(const nlohmann::json& before_file, const nlohmann::json& now, const std::string& source) {
  nlohmann::json before = before_file;
  // Studies from before the image-tower settings existed ran the default size.
  if (before.is_object()) {
    const nlohmann::json defaults = ModelSpec{}.ToJson();
    for (auto it = defaults.begin(); it != defaults.end(); ++it) {
      if (!before.contains(it.key())) before[it.key()] = it.value();
    }
  }
  for (auto it = now.begin(); it != now.end(); ++it) {
    if (!before.is_object() || !before.contains(it.key()) || before.at(it.key()) != it.value()) {
      throw Error("--resume: " + source + " has " + it.key() + " = " +
                  (before.is_object() && before.contains(it.key()) ? before.at(it.key()).dump() : "nothing") +
                  " but this run " + it.value().dump() + " (resume with the same arguments)");
    }
  }
}

nlohmann::json StudyRowToJson(const VlmStudyRow& r, const std::vector<std::string>& captions) {
  return {{"size", r.size}, {"epochs", r.epochs}, {"samples_seen", r.samples_seen},
          {"precision", r.heldout.Precision()}, {"recall", r.heldout.Recall()},
          {"tp", r.heldout.tp}, {"fp", r.heldout.fp}, {"fn", r.heldout.fn}, {"tn", r.heldout.tn},
          {"heldout_loss", r.heldout.loss}, {"heldout_samples", r.heldout_samples},
          {"train_samples_per_s", r.train_samples_per_s}, {"train_seconds", r.train_seconds},
          {"wall_seconds", r.wall_seconds}, {"per_caption", PerCaptionJson(r.heldout, captions)}};
}

VlmStudyRow StudyRowFromJson(const nlohmann::json& j) {
  VlmStudyRow r;
  r.size = j.at("size"), r.epochs = j.at("epochs"), r.samples_seen = j.at("samples_seen");
  r.heldout.tp = j.at("tp"), r.heldout.fp = j.at("fp"), r.heldout.fn = j.at("fn"), r.heldout.tn = j.at("tn");
  r.heldout.loss = j.at("heldout_loss");
  for (const nlohmann::json& c : j.at("per_caption")) {
    r.heldout.per_caption.push_back({c.at("tp").get<int64_t>(), c.at("fp").get<int64_t>(), c.at("fn").get<int64_t>(),
                                     c.at("tn").get<int64_t>()});
  }
  r.heldout_samples = j.at("heldout_samples"), r.train_samples_per_s = j.at("train_samples_per_s");
  r.train_seconds = j.at("train_seconds"), r.wall_seconds = j.at("wall_seconds");
  return r;
}

std::string StudyPlotCommand(const std::string& dir) {
  return "python3 scripts/plot_vlm_study.py " + dir + "/study.csv " + dir + "/study.png";
}

VlmStudyResult RunVlmStudy(const VlmStudyConfig& cfg, const StudyLog& log) {
  std::vector<int64_t> sizes = cfg.sizes;
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  if (sizes.empty()) throw Error("vlm study: no training set sizes given");
  if (sizes.front() <= 0) throw Error("vlm study: training set size " + std::to_string(sizes.front()) + " is not positive");
  if (cfg.seed == cfg.heldout_seed) {
    throw Error("--seed and --heldout-seed are both " + std::to_string(cfg.seed) +
                ": the held-out renders would repeat training renders");
  }
  const std::string& dir = cfg.out;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("cannot create --out '" + dir + "': " + ec.message());

  nlohmann::json config = StudySettingsJson(cfg);
  const std::string config_path = dir + "/config.json";
  if (cfg.resume && std::filesystem::exists(config_path)) {
    CheckStudyResumable(ReadJsonOrNothing(config_path), config, config_path);
  }
  nlohmann::json epochs = nlohmann::json::object();
  for (int64_t n : sizes) epochs[std::to_string(n)] = StudyEpochs(cfg, n);
  config["threads"] = cfg.threads;
  config["epochs_per_size"] = epochs;
  config["resume"] = cfg.resume;
  WriteTextFile(config_path, config.dump(1) + "\n");

  // Data: the held-out set and one training set whose prefixes are the smaller sizes.
  VlmDataSpec heldout_spec;
  heldout_spec.seed = cfg.heldout_seed;
  heldout_spec.pairs = cfg.heldout;
  heldout_spec.threads = cfg.threads > 0 ? cfg.threads : std::max(1u, std::thread::hardware_concurrency());
  heldout_spec.progress = cfg.progress;
  VlmDataSpec train_spec = heldout_spec;
  train_spec.seed = cfg.seed;
  train_spec.pairs = sizes.back();
  const std::string heldout_path = fmt::format("{}/heldout_{}.h5", dir, cfg.heldout);
  const std::string train_path = fmt::format("{}/train_{}.h5", dir, sizes.back());
  EnsureDataset(heldout_path, heldout_spec, "held-out", log);
  EnsureDataset(train_path, train_spec, "training", log);
  const VlmDataset heldout = LoadVlmDataset(heldout_path);
  const VlmDataset train = LoadVlmDataset(train_path);
  if (heldout.captions != train.captions) throw Error(heldout_path + " and " + train_path + " have different captions");

  VlmStudyResult result;
  result.captions = train.captions;
  result.heldout_samples = heldout.size();
  result.csv_path = dir + "/study.csv";
  result.per_caption_csv_path = dir + "/study_per_caption.csv";
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const int64_t n = sizes[k];
    const std::string model_dir = fmt::format("{}/model_{}", dir, n);
    const std::string metrics_path = model_dir + "/metrics.json";
    TrainConfig tc;
    tc.epochs = StudyEpochs(cfg, n);
    tc.eval_every = std::max(1, tc.epochs / cfg.evals);
    tc.seed = cfg.train_seed;
    tc.gamma = cfg.gamma;
    tc.progress = cfg.progress;
    tc.checkpoint_dir = model_dir + "/checkpoint";
    tc.checkpoint_every = tc.eval_every;
    const nlohmann::json before = cfg.resume ? ReadJsonOrNothing(metrics_path) : nlohmann::json();
    if (before.is_object() && before.value("complete", false) && before.value("epochs", -1) == tc.epochs) {
      result.rows.push_back(StudyRowFromJson(before));
      log(fmt::format("size {} ({}/{}): finished before, read {}", n, k + 1, sizes.size(), metrics_path));
    } else {
      if (cfg.resume && std::filesystem::exists(tc.checkpoint_dir + "/" + kCheckpointFile)) tc.resume_from = tc.checkpoint_dir;
      log(fmt::format("size {} ({}/{}): {} epochs, {} samples{}", n, k + 1, sizes.size(), tc.epochs, tc.epochs * n,
                      tc.resume_from.empty() ? "" : " (resuming from its checkpoint)"));
      const VlmStudyRow row = TrainSize(cfg, n, train, train_path, heldout, model_dir, tc);
      result.rows.push_back(row);
      log(fmt::format("size {}: precision {:.4f} recall {:.4f} (tp {} fp {} fn {}), {:.0f} s", n, row.heldout.Precision(),
                      row.heldout.Recall(), row.heldout.tp, row.heldout.fp, row.heldout.fn, row.wall_seconds));
    }
    WriteTextFile(result.csv_path, StudyCsv(result.rows));
    WriteTextFile(result.per_caption_csv_path, PerCaptionCsv(result.rows, result.captions));
  }
  return result;
}

}  // namespace lcagent::vlm
