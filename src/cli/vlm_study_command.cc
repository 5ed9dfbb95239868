// `lcagent vlm-study`: the paper's VLM data-size study (appendix "Finetuning CLIP on in-domain
// Data"): precision and recall at gamma on a fixed held-out set against the number of training
// pairs, as CSV files and a PNG plot.
//
//   DIR/heldout_<H>.h5            H renders (--heldout-seed), never trained on; reused when its
//                                 attributes and row count match, rendered otherwise
//   DIR/train_<max>.h5            max(sizes) renders (--seed); size N trains on the first N
//   DIR/model_<N>/                the model (vlm-train's layout), metrics.json, checkpoint/
//   DIR/study.csv                 one row per size: epochs, samples seen, pooled P/R, counts, times
//   DIR/study_per_caption.csv     per size and caption: tp, fp, fn, tn, precision, recall
//   DIR/study.png                 precision and recall against size (log x)
//   DIR/config.json               the arguments and the derived epochs per size
// Each size trains for max(min_epochs, ceil(min_samples / N)) epochs, so small sets are not
// starved of gradient steps. The CSVs and the plot are rewritten after every size. --resume
// continues an interrupted study: finished sizes are read back, a partly trained one continues
// from its checkpoint (same weights as an uninterrupted run at the same --threads).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <torch/torch.h>

#include "cli/commands.h"
#include "cli/vlm_model_options.h"
#include "core/error.h"
#include "io/line_plot.h"
#include "vlm/detector.h"
#include "vlm/render_dataset.h"
#include "vlm/trainer.h"
#include "vlm/vlm_dataset.h"

namespace lcagent::cli {
namespace {

// Parses "100,300,1000" into sorted, distinct positive sizes; throws naming the bad entry.
std::vector<int64_t> ParseSizes(const std::string& text) {
  std::vector<int64_t> sizes;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    const std::string t = b == std::string::npos ? "" : item.substr(b, e - b + 1);
    std::size_t used = 0;
    long long v = 0;
    try {
      v = std::stoll(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (t.empty() || used != t.size() || v <= 0) {
      throw Error("--sizes: '" + t + "' is not a positive integer (want e.g. --sizes 100,300,1000)");
    }
    sizes.push_back(v);
  }
  if (sizes.empty()) throw Error("--sizes: no sizes given (want e.g. --sizes 100,300,1000)");
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  return sizes;
}

// One size's outcome: a row of study.csv plus the per-caption counts.
struct StudyRow {
  int64_t size = 0;
  int epochs = 0;
  int64_t samples_seen = 0;
  vlm::DetectionMetrics heldout;
  int64_t heldout_samples = 0;
  double train_samples_per_s = 0.0;
  double train_seconds = 0.0;  // pure training time (no evaluation), over all resumptions
  double wall_seconds = 0.0;   // wall time of training and evaluation in this invocation

  nlohmann::json ToJson(const std::vector<std::string>& captions) const {
    nlohmann::json per = nlohmann::json::array();
    for (std::size_t j = 0; j < heldout.per_caption.size(); ++j) {
      const auto& r = heldout.per_caption[j];
      per.push_back({{"caption", captions[j]}, {"tp", r[0]}, {"fp", r[1]}, {"fn", r[2]}, {"tn", r[3]},
                     {"precision", r[0] + r[1] ? double(r[0]) / double(r[0] + r[1]) : 1.0},
                     {"recall", r[0] + r[2] ? double(r[0]) / double(r[0] + r[2]) : 1.0}});
    }
    return {{"size", size}, {"epochs", epochs}, {"samples_seen", samples_seen},
            {"precision", heldout.Precision()}, {"recall", heldout.Recall()},
            {"tp", heldout.tp}, {"fp", heldout.fp}, {"fn", heldout.fn}, {"tn", heldout.tn},
            {"heldout_loss", heldout.loss}, {"heldout_samples", heldout_samples},
            {"train_samples_per_s", train_samples_per_s}, {"train_seconds", train_seconds},
            {"wall_seconds", wall_seconds}, {"per_caption", per}};
  }

  static StudyRow FromJson(const nlohmann::json& j) {
    StudyRow r;
    r.size = j.at("size"), r.epochs = j.at("epochs"), r.samples_seen = j.at("samples_seen");
    r.heldout.tp = j.at("tp"), r.heldout.fp = j.at("fp"), r.heldout.fn = j.at("fn"), r.heldout.tn = j.at("tn");
    r.heldout.loss = j.at("heldout_loss");
    for (const nlohmann::json& c : j.at("per_caption")) r.heldout.per_caption.push_back({c.at("tp").get<int64_t>(), c.at("fp").get<int64_t>(), c.at("fn").get<int64_t>(), c.at("tn").get<int64_t>()});
    r.heldout_samples = j.at("heldout_samples"), r.train_samples_per_s = j.at("train_samples_per_s");
    r.train_seconds = j.at("train_seconds"), r.wall_seconds = j.at("wall_seconds");
    return r;
  }
};

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  if (!out || !(out << text) || !out.flush()) throw Error("cannot write '" + path + "'");
}

// study.csv, study_per_caption.csv and study.png for the rows so far.
void WriteOutputs(const std::string& dir, const std::vector<StudyRow>& rows, const std::vector<std::string>& captions,
                  double gamma) {
  std::ostringstream csv, per;
  csv << "size,epochs,samples_seen,precision,recall,tp,fp,fn,tn,heldout_samples,train_samples_per_s,train_seconds,"
         "wall_seconds\n";
  per << "size,caption,tp,fp,fn,tn,precision,recall\n";
  for (const StudyRow& r : rows) {
    csv << fmt::format("{},{},{},{:.4f},{:.4f},{},{},{},{},{},{:.1f},{:.1f},{:.1f}\n", r.size, r.epochs, r.samples_seen,
                       r.heldout.Precision(), r.heldout.Recall(), r.heldout.tp, r.heldout.fp, r.heldout.fn,
                       r.heldout.tn, r.heldout_samples, r.train_samples_per_s, r.train_seconds, r.wall_seconds);
    for (std::size_t j = 0; j < r.heldout.per_caption.size(); ++j) {
      const auto& c = r.heldout.per_caption[j];
      per << fmt::format("{},\"{}\",{},{},{},{},{:.4f},{:.4f}\n", r.size, captions[j], c[0], c[1], c[2], c[3],
                         c[0] + c[1] ? double(c[0]) / double(c[0] + c[1]) : 1.0,
                         c[0] + c[2] ? double(c[0]) / double(c[0] + c[2]) : 1.0);
    }
  }
  WriteText(dir + "/study.csv", csv.str());
  WriteText(dir + "/study_per_caption.csv", per.str());
  PlotSeries precision{"precision", {}, {}, PlotColor(0), PlotMarker::kCircle};
  PlotSeries recall{"recall", {}, {}, PlotColor(1), PlotMarker::kSquare};
  for (const StudyRow& r : rows) {
    precision.x.push_back(double(r.size)), precision.y.push_back(r.heldout.Precision());
    recall.x.push_back(double(r.size)), recall.y.push_back(r.heldout.Recall());
  }
  PlotSpec spec;
  spec.title = fmt::format("VLM vs training pairs ({} held-out renders)", rows.empty() ? 0 : rows[0].heldout_samples);
  spec.x_label = "image-caption pairs used for training";
  spec.y_label = fmt::format("held-out score at gamma {}", gamma);
  spec.log_x = true;
  spec.width = 720, spec.height = 480;
  WriteLinePlot(dir + "/study.png", spec, {precision, recall});
}

// Reuses `path` when it holds exactly `spec`'s renders, renders it otherwise.
void EnsureDataset(const std::string& path, const vlm::VlmDataSpec& spec, const char* what) {
  std::string why;
  if (vlm::VlmDatasetMatches(path, spec, &why)) {
    std::fprintf(stderr, "vlm-study: reusing %s set %s (%lld renders, seed %llu)\n", what, path.c_str(),
                 static_cast<long long>(spec.pairs), static_cast<unsigned long long>(spec.seed));
    return;
  }
  std::fprintf(stderr, "vlm-study: rendering %s set %s (%lld renders, seed %llu; %s)\n", what, path.c_str(),
               static_cast<long long>(spec.pairs), static_cast<unsigned long long>(spec.seed), why.c_str());
  vlm::RenderVlmDataset(path, spec);
}

}  // namespace

void AddVlmStudyCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string sizes = "100,300,1000,3000,10000";
    int64_t heldout = 2000;
    std::string out;
    uint64_t seed = 7, heldout_seed = 101, train_seed = 0;
    int min_epochs = 40;
    int64_t min_samples = 40000;
    int evals = 4;
    int threads = 0;
    double gamma = 0.8;
    bool resume = false;
    VlmModelOptions model;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "vlm-study", "The VLM data-size study: precision/recall at gamma on a fixed held-out set against training pairs");
  sub->add_option("--sizes", opt->sizes, "Training set sizes, comma-separated")->capture_default_str();
  sub->add_option("--heldout", opt->heldout, "Held-out renders (never trained on)")->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--out", opt->out, "Study directory (data, models, CSVs, plot)")->required();
  sub->add_option("--seed", opt->seed, "Seed of the training renders")->capture_default_str();
  sub->add_option("--heldout-seed", opt->heldout_seed, "Seed of the held-out renders")->capture_default_str();
  sub->add_option("--train-seed", opt->train_seed, "Seed of the weights and the shuffling")->capture_default_str();
  sub->add_option("--min-epochs", opt->min_epochs, "Epochs at least, per size")->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--min-samples", opt->min_samples, "Training samples seen at least, per size (more epochs for small sizes)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--evals", opt->evals, "Held-out evaluations per size (the last epoch always)")->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--gamma", opt->gamma, "Cosine threshold")->capture_default_str();
  sub->add_option("--threads", opt->threads, "Torch threads and renderers (0: libtorch default, all cores)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_flag("--resume", opt->resume, "Continue an interrupted study in --out (same arguments)");
  opt->model.Add(*sub);
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    const std::vector<int64_t> sizes = ParseSizes(opt->sizes);
    if (opt->seed == opt->heldout_seed) {
      throw Error("--seed and --heldout-seed are both " + std::to_string(opt->seed) +
                  ": the held-out renders would repeat training renders");
    }
    if (opt->threads > 0) torch::set_num_threads(opt->threads);
    const int render_threads = opt->threads > 0 ? opt->threads : std::max(1u, std::thread::hardware_concurrency());
    const std::string dir = opt->out;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw Error("cannot create --out '" + dir + "': " + ec.message());

    auto epochs_for = [&](int64_t n) {
      return static_cast<int>(std::max<int64_t>(opt->min_epochs, (opt->min_samples + n - 1) / n));
    };
    nlohmann::json config = {{"sizes", sizes},
                             {"heldout", opt->heldout},
                             {"seed", opt->seed},
                             {"heldout_seed", opt->heldout_seed},
                             {"train_seed", opt->train_seed},
                             {"min_epochs", opt->min_epochs},
                             {"min_samples", opt->min_samples},
                             {"evals", opt->evals},
                             {"gamma", opt->gamma}};
    config.update(opt->model.ToJson());
    const std::string config_path = dir + "/config.json";
    if (opt->resume && std::filesystem::exists(config_path)) {
      std::ifstream in(config_path);
      nlohmann::json before = nlohmann::json::parse(in, nullptr, false);
      // Studies from before the image-tower flags existed ran the default size.
      if (before.is_object()) {
        const nlohmann::json defaults = VlmModelOptions{}.ToJson();
        for (auto it = defaults.begin(); it != defaults.end(); ++it) {
          if (!before.contains(it.key())) before[it.key()] = it.value();
        }
      }
      for (auto it = config.begin(); it != config.end(); ++it) {
        if (!before.is_object() || !before.contains(it.key()) || before.at(it.key()) != it.value()) {
          throw Error("--resume: " + config_path + " has " + it.key() + " = " +
                      (before.is_object() && before.contains(it.key()) ? before.at(it.key()).dump() : "nothing") +
                      " but this run " + it.value().dump() + " (resume with the same arguments)");
        }
      }
    }
    nlohmann::json epochs = nlohmann::json::object();
    for (int64_t n : sizes) epochs[std::to_string(n)] = epochs_for(n);
    config["threads"] = opt->threads;
    config["epochs_per_size"] = epochs;
    config["resume"] = opt->resume;
    WriteText(config_path, config.dump(1) + "\n");

    // Data: the held-out set and one training set whose prefixes are the smaller sizes.
    vlm::VlmDataSpec heldout_spec;
    heldout_spec.seed = opt->heldout_seed;
    heldout_spec.pairs = opt->heldout;
    heldout_spec.threads = render_threads;
    vlm::VlmDataSpec train_spec = heldout_spec;
    train_spec.seed = opt->seed;
    train_spec.pairs = sizes.back();
    const std::string heldout_path = fmt::format("{}/heldout_{}.h5", dir, opt->heldout);
    const std::string train_path = fmt::format("{}/train_{}.h5", dir, sizes.back());
    EnsureDataset(heldout_path, heldout_spec, "held-out");
    EnsureDataset(train_path, train_spec, "training");
    const vlm::VlmDataset heldout = vlm::LoadVlmDataset(heldout_path);
    const vlm::VlmDataset train = vlm::LoadVlmDataset(train_path);
    if (heldout.captions != train.captions) throw Error(heldout_path + " and " + train_path + " have different captions");

    std::vector<StudyRow> rows;
    for (std::size_t k = 0; k < sizes.size(); ++k) {
      const int64_t n = sizes[k];
      const std::string model_dir = fmt::format("{}/model_{}", dir, n);
      const std::string metrics_path = model_dir + "/metrics.json";
      vlm::TrainConfig tc;
      tc.epochs = epochs_for(n);
      tc.eval_every = std::max(1, tc.epochs / opt->evals);
      tc.seed = opt->train_seed;
      tc.gamma = opt->gamma;
      tc.checkpoint_dir = model_dir + "/checkpoint";
      tc.checkpoint_every = tc.eval_every;
      if (opt->resume && std::filesystem::exists(metrics_path)) {
        std::ifstream in(metrics_path);
        const nlohmann::json m = nlohmann::json::parse(in, nullptr, false);
        if (m.is_object() && m.value("complete", false) && m.value("epochs", -1) == tc.epochs) {
          rows.push_back(StudyRow::FromJson(m));
          std::fprintf(stderr, "vlm-study: size %lld (%zu/%zu): finished before, read %s\n", static_cast<long long>(n),
                       k + 1, sizes.size(), metrics_path.c_str());
          WriteOutputs(dir, rows, train.captions, opt->gamma);
          continue;
        }
      }
      if (opt->resume && std::filesystem::exists(tc.checkpoint_dir + "/" + vlm::kCheckpointFile)) {
        tc.resume_from = tc.checkpoint_dir;
      }
      std::fprintf(stderr, "vlm-study: size %lld (%zu/%zu): %d epochs, %lld samples%s\n", static_cast<long long>(n),
                   k + 1, sizes.size(), tc.epochs, static_cast<long long>(tc.epochs * n),
                   tc.resume_from.empty() ? "" : " (resuming from its checkpoint)");
      const vlm::VlmDataset subset = train.First(n);
      if (subset.size() != n) throw Error(train_path + " has " + std::to_string(train.size()) + " renders, fewer than " + std::to_string(n));
      torch::manual_seed(opt->train_seed);
      const VlmModelChoice built = opt->model.Build(subset, opt->gamma, /*load_weights=*/tc.resume_from.empty());
      vlm::ClipModel model = built.model;
      const auto t0 = std::chrono::steady_clock::now();
      const vlm::TrainResult r = vlm::TrainVlm(model, *built.tokenizer, subset, &heldout, tc);
      StudyRow row;
      row.size = n;
      row.epochs = r.epochs_done;
      row.samples_seen = int64_t(r.epochs_done) * n;
      row.heldout = r.heldout;
      row.heldout_samples = r.heldout_samples;
      row.train_samples_per_s = r.samples_per_second;
      row.train_seconds = r.samples_per_second > 0 ? double(row.samples_seen) / r.samples_per_second : 0.0;
      row.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      vlm::SaveModelDir(model_dir, model, *built.tokenizer);
      nlohmann::json m = row.ToJson(train.captions);
      m["complete"] = true;
      m["resumed_from_epoch"] = r.resumed_from_epoch;
      WriteText(metrics_path, m.dump(1) + "\n");
      rows.push_back(row);
      WriteOutputs(dir, rows, train.captions, opt->gamma);
      std::fprintf(stderr, "vlm-study: size %lld: precision %.4f recall %.4f (tp %lld fp %lld fn %lld), %.0f s\n",
                   static_cast<long long>(n), row.heldout.Precision(), row.heldout.Recall(),
                   static_cast<long long>(row.heldout.tp), static_cast<long long>(row.heldout.fp),
                   static_cast<long long>(row.heldout.fn), row.wall_seconds);
    }

    nlohmann::json out_rows = nlohmann::json::array();
    std::ostringstream human;
    human << "VLM data-size study in " << dir << " (" << heldout.size() << " held-out renders, gamma " << opt->gamma
          << ")\n    size  epochs  precision  recall  seconds\n";
    for (const StudyRow& r : rows) {
      out_rows.push_back(r.ToJson(train.captions));
      human << fmt::format("{:>8}  {:>6}  {:>9.4f}  {:>6.4f}  {:>7.0f}\n", r.size, r.epochs, r.heldout.Precision(),
                           r.heldout.Recall(), r.wall_seconds);
    }
    human << "wrote " << dir << "/study.csv, study_per_caption.csv, study.png\n";
    PrintResult(global, {{"out", dir}, {"heldout_samples", heldout.size()}, {"gamma", opt->gamma}, {"rows", out_rows}},
                human.str());
  });
}

}  // namespace lcagent::cli
