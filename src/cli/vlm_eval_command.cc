// `lcagent vlm-eval`: how a trained VLM's detections agree with the annotator's ground truth on a
// dataset (confusion counts per caption at gamma), e.g. on states a random policy visits.
#include <cstdio>
#include <sstream>

#include "cli/commands.h"
#include "core/error.h"
#include "vlm/detection_metrics.h"
#include "vlm/detector.h"
#include "vlm/vlm_dataset.h"
#include "vlm/shipped_vlms.h"

namespace lcagent::cli {

void AddVlmEvalCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string model;
    std::string data;
    double gamma = -2.0;
    int64_t batch = 64;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("vlm-eval", "Confusion counts of a VLM's detections against the annotator's labels");
  sub->add_option("--model", opt->model, "Model directory from `lcagent vlm-train`, or a shipped one by name (" + vlm::ShippedVlmNames() + ")")->required();
  sub->add_option("--data", opt->data, "Dataset (.h5 from `lcagent vlm-data`)")->required();
  sub->add_option("--gamma", opt->gamma, "Cosine threshold (default: the model's)");
  sub->add_option("--batch", opt->batch, "Images per forward")->capture_default_str()->check(CLI::PositiveNumber);
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    const vlm::Detector detector = vlm::Detector::Load(opt->model);
    const vlm::VlmDataset data = vlm::LoadVlmDataset(opt->data);
    const double gamma = opt->gamma > -1.5 ? opt->gamma : detector.gamma();
    const int64_t n = data.size();
    const int64_t c = static_cast<int64_t>(data.captions.size());
    std::vector<std::array<int64_t, 4>> counts(c, {0, 0, 0, 0});  // tp, fp, fn, tn
    for (int64_t b = 0; b < n; b += opt->batch) {
      const int64_t e = std::min(n, b + opt->batch);
      const torch::Tensor hit = detector.Detect(data.images.slice(0, b, e), data.captions, gamma).to(torch::kBool);
      const torch::Tensor truth = data.labels.slice(0, b, e).to(torch::kBool);
      for (int64_t j = 0; j < c; ++j) {
        const torch::Tensor h = hit.select(1, j), t = truth.select(1, j);
        counts[j][0] += (h & t).sum().item<int64_t>();
        counts[j][1] += (h & ~t).sum().item<int64_t>();
        counts[j][2] += (~h & t).sum().item<int64_t>();
        counts[j][3] += (~h & ~t).sum().item<int64_t>();
      }
    }
    std::array<int64_t, 4> all{0, 0, 0, 0};
    nlohmann::json per = nlohmann::json::array();
    std::ostringstream human;
    human << "VLM " << opt->model << " vs annotator on " << opt->data << " (" << n << " observations, gamma " << gamma
          << ")\n      tp      fp      fn      tn  caption\n";
    for (int64_t j = 0; j < c; ++j) {
      for (int k = 0; k < 4; ++k) all[k] += counts[j][k];
      per.push_back({{"caption", data.captions[j]}, {"tp", counts[j][0]}, {"fp", counts[j][1]},
                     {"fn", counts[j][2]}, {"tn", counts[j][3]}});
      char line[256];
      std::snprintf(line, sizeof(line), "%8lld%8lld%8lld%8lld  %s\n", (long long)counts[j][0], (long long)counts[j][1],
                    (long long)counts[j][2], (long long)counts[j][3], data.captions[j].c_str());
      human << line;
    }
    const double precision = vlm::PrecisionOf(all[0], all[1]);
    const double recall = vlm::RecallOf(all[0], all[2]);
    human << "pooled: precision " << precision << ", recall " << recall << " (tp " << all[0] << ", fp " << all[1]
          << ", fn " << all[2] << ", tn " << all[3] << ")\n";
    const nlohmann::json j = {{"model", opt->model}, {"data", opt->data}, {"observations", n}, {"gamma", gamma},
                              {"precision", precision}, {"recall", recall},
                              {"tp", all[0]}, {"fp", all[1]}, {"fn", all[2]}, {"tn", all[3]}, {"per_caption", per}};
    PrintResult(global, j, human.str());
  });
}

}  // namespace lcagent::cli
