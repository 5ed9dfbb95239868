// Detection quality of the VLM at a threshold: confusion counts pooled over captions and per
// caption, and the one place precision and recall are computed from them.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lcagent::vlm {

// tp / (tp + fp); 1 when nothing was predicted positive.
inline double PrecisionOf(int64_t tp, int64_t fp) { return tp + fp ? double(tp) / double(tp + fp) : 1.0; }
// tp / (tp + fn); 1 when there were no positives.
inline double RecallOf(int64_t tp, int64_t fn) { return tp + fn ? double(tp) / double(tp + fn) : 1.0; }

// Confusion counts of one caption (or pooled): tp, fp, fn, tn in that order.
using ConfusionCounts = std::array<int64_t, 4>;

// Detection quality at a threshold, pooled over captions and per caption.
struct DetectionMetrics {
  int64_t tp = 0, fp = 0, fn = 0, tn = 0;  // pooled over all (image, caption) pairs
  std::vector<ConfusionCounts> per_caption;  // tp, fp, fn, tn per caption (dataset column order)
  double loss = 0.0;                         // mean BCE of the training objective (trainer.h)
  // Pooled precision (PrecisionOf).
  double Precision() const { return PrecisionOf(tp, fp); }
  // Pooled recall (RecallOf).
  double Recall() const { return RecallOf(tp, fn); }
};

// One JSON object per caption: {caption, tp, fp, fn, tn, precision, recall}; `captions` names the
// rows of `m.per_caption` (throws lcagent::Error when the counts differ).
nlohmann::json PerCaptionJson(const DetectionMetrics& m, const std::vector<std::string>& captions);

}  // namespace lcagent::vlm
