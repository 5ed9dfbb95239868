#include "vlm/detection_metrics.h"

#include "core/error.h"

namespace lcagent::vlm {

nlohmann::json PerCaptionJson(const DetectionMetrics& m, const std::vector<std::string>& captions) {
  if (captions.size() != m.per_caption.size()) {
    throw Error("detection metrics: " + std::to_string(m.per_caption.size()) + " per-caption rows for " +
                std::to_string(captions.size()) + " captions");
  }
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t j = 0; j < captions.size(); ++j) {
    const ConfusionCounts& c = m.per_caption[j];
    out.push_back({{"caption", captions[j]}, {"tp", c[0]}, {"fp", c[1]}, {"fn", c[2]}, {"tn", c[3]},
                   {"precision", PrecisionOf(c[0], c[1])}, {"recall", RecallOf(c[0], c[2])}});
  }
  return out;
}

}  // namespace lcagent::vlm
