// Rendering labelled VLM datasets from the simulator: scenes from the SceneSampler, both cameras,
// every caption's truth from the annotator, and the state vector of the scene (/states, the
// trainer's auxiliary targets) (what `lcagent vlm-data` and `lcagent vlm-study` write).
//
// Sample i is drawn from DeriveSeed(seed, i) alone, so the file depends on neither the thread count
// nor the batch size, and two files of one seed agree on their common prefix.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "env/scene_sampler.h"
#include "env/stack_env.h"
#include "vlm/vlm_dataset.h"

namespace lcagent::vlm {

// What to render.
struct VlmDataSpec {
  StackEnvConfig env;              // scene file and workspace (defaults: the standard scene)
  uint64_t seed = 0;               // seed of the scene draws
  int64_t pairs = 1000;            // samples
  std::optional<SceneKind> kind;   // only this scene kind; unset: the SceneSampler's mix
  bool variety = false;            // draw the tool, lights and cameras varied (env/appearance_variety.h)
  double holders = 0.0;            // with variety: share of the varied samples drawn with a holder
  double in_motion = 0.0;          // share of the mix drawn as SceneKind::kHeldInMotion instead
  int threads = 1;                 // parallel renderers
  bool progress = true;            // progress line on stderr
};

// What was rendered.
struct VlmDataSummary {
  int64_t pairs = 0;
  std::vector<std::string> captions;            // label-column order
  std::vector<int64_t> positives;               // true labels per caption
  std::map<std::string, int64_t> kind_counts;   // samples per scene kind
  double seconds = 0.0;                         // wall time
};

// The root attributes a dataset of `spec` carries (seed, pairs, scene parameters, kinds, generator);
// seed and pairs are integers, the scene's sizes doubles.
std::map<std::string, VlmAttribute> VlmDataAttributes(const VlmDataSpec& spec);

// Renders `spec.pairs` samples into a new dataset file at `path` (truncating it). Throws
// lcagent::Error on rendering (EGL) or file errors.
VlmDataSummary RenderVlmDataset(const std::string& path, const VlmDataSpec& spec);

// Whether `path` holds a complete dataset rendered with `spec`: the format, captions, seed, pairs,
// scene kinds (absent, in files older than `vlm-data --kind`: the mix) and scene parameters in its
// attributes, and `pairs` rows of images and labels. When not, `why` (if given) says what differs
// ("missing", "seed 7, wanted 8", ...). Never throws for a missing or unreadable file.
bool VlmDatasetMatches(const std::string& path, const VlmDataSpec& spec, std::string* why = nullptr);

}  // namespace lcagent::vlm
