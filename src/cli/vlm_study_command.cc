// `lcagent vlm-study`: the VLM data-size study (vlm/vlm_study.h has the layout it writes); the
// figure is drawn afterwards by the printed scripts/plot_vlm_study.py command.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <sstream>

#include <fmt/format.h>
#include <torch/torch.h>

#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "cli/logging.h"
#include "cli/vlm_model_options.h"
#include "core/error.h"
#include "vlm/vlm_study.h"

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

}  // namespace

void AddVlmStudyCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string sizes = "100,300,1000,3000,10000";
    vlm::VlmStudyConfig study;
  };
  auto opt = std::make_shared<Options>();
  vlm::VlmStudyConfig& s = opt->study;
  CLI::App* sub = app.add_subcommand(
      "vlm-study", "The VLM data-size study: precision/recall at gamma on a fixed held-out set against training pairs");
  sub->add_option("--sizes", opt->sizes, "Training set sizes, comma-separated")->capture_default_str();
  sub->add_option("--heldout", s.heldout, "Held-out renders (never trained on)")->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--out", s.out, "Study directory (data, models, CSVs)")->required();
  sub->add_option("--seed", s.seed, "Seed of the training renders")->capture_default_str();
  sub->add_option("--heldout-seed", s.heldout_seed, "Seed of the held-out renders")->capture_default_str();
  sub->add_option("--train-seed", s.train_seed, "Seed of the weights and the shuffling")->capture_default_str();
  sub->add_option("--min-epochs", s.min_epochs, "Epochs at least, per size")->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--min-samples", s.min_samples, "Training samples seen at least, per size (more epochs for small sizes)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--evals", s.evals, "Held-out evaluations per size (the last epoch always)")->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--gamma", s.gamma, "Cosine threshold")->capture_default_str();
  sub->add_option("--threads", s.threads, "Torch threads and renderers (0: libtorch default, all cores)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_flag("--resume", s.resume, "Continue an interrupted study in --out (same arguments)");
  AddVlmModelFlags(*sub, s.model);
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    vlm::VlmStudyConfig& cfg = opt->study;
    cfg.sizes = ParseSizes(opt->sizes);
    cfg.progress = !global.quiet;
    LogToRunDirectory(cfg.out);
    if (cfg.threads > 0) torch::set_num_threads(cfg.threads);
    const vlm::VlmStudyResult r =
        vlm::RunVlmStudy(cfg, [](const std::string& line) { spdlog::info("{}", line); });
    const std::string plot = vlm::StudyPlotCommand(cfg.out);
    nlohmann::json rows = nlohmann::json::array();
    std::ostringstream human;
    human << "VLM data-size study in " << cfg.out << " (" << r.heldout_samples << " held-out renders, gamma "
          << cfg.gamma << ")\n    size  epochs  precision  recall  seconds\n";
    for (const vlm::VlmStudyRow& row : r.rows) {
      rows.push_back(vlm::StudyRowToJson(row, r.captions));
      human << fmt::format("{:>8}  {:>6}  {:>9.4f}  {:>6.4f}  {:>7.0f}\n", row.size, row.epochs, row.heldout.Precision(),
                           row.heldout.Recall(), row.wall_seconds);
    }
    human << "wrote " << r.csv_path << ", " << r.per_caption_csv_path << "\nfigure (matplotlib): " << plot << "\n";
    PrintResult(global,
                {{"out", cfg.out}, {"heldout_samples", r.heldout_samples}, {"gamma", cfg.gamma}, {"rows", rows},
                 {"csv", r.csv_path}, {"per_caption_csv", r.per_caption_csv_path}, {"plot_command", plot}},
                human.str());
  });
}

}  // namespace lcagent::cli
