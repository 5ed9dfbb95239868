#include "vlm/render_dataset.h"

#include <array>
#include <atomic>
#include <cstring>
#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "core/caption.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/rng.h"
#include "core/text.h"
#include "env/annotator.h"
#include "env/appearance_variety.h"
#include "env/renderer.h"
#include "env/world_state.h"
#include "io/hdf5_file.h"
#include "vlm/vlm_dataset.h"

namespace lcagent::vlm {

namespace {

// The "variety" attribute: what was varied (the text of files made before holders existed when
// there are none).
std::string VarietyText(const VlmDataSpec& spec) {
  if (!spec.variety) return "none";
  if (spec.holders <= 0) return "tool look, lights, cameras";
  return "tool look, holders in " + fmt::format("{:g}", spec.holders) + " of the varied samples, lights, cameras";
}

}  // namespace

std::map<std::string, VlmAttribute> VlmDataAttributes(const VlmDataSpec& spec) {
  return {{"seed", spec.seed},
          {"pairs", std::int64_t{spec.pairs}},
          {"scene", spec.env.scene_path.empty() ? "assets/stack_scene.xml" : spec.env.scene_path},
          {"workspace_half", spec.env.workspace_half},
          {"spawn_half", spec.env.spawn_half},
          {"cameras", "front_left,front_right"},
          {"kinds", spec.kind ? SceneKindName(*spec.kind)
                    : spec.in_motion > 0 ? fmt::format("mix, held_in_motion in {:g}", spec.in_motion)
                                         : "mix"},
          {"variety", VarietyText(spec)},
          {"generator", "lcagent vlm-data (SceneSampler: scripted scenes + random policy, annotator labels)"}};
}

VlmDataSummary RenderVlmDataset(const std::string& path, const VlmDataSpec& spec) {
  if (spec.pairs <= 0) throw Error("VLM data: pairs must be positive, got " + std::to_string(spec.pairs));
  if (!(spec.holders >= 0 && spec.holders <= 1)) {
    throw Error("VLM data: the share of samples with a holder must be in [0, 1], got " + fmt::format("{:g}", spec.holders));
  }
  if (!(spec.in_motion >= 0 && spec.in_motion <= 1)) {
    throw Error("VLM data: the share of held-in-motion scenes must be in [0, 1], got " + fmt::format("{:g}", spec.in_motion));
  }
  if (spec.holders > 0 && !spec.variety) throw Error("VLM data: holders are part of the variety; pass --variety with --holders");
  const int threads = std::max(1, spec.threads);
  StackEnv prototype(spec.env, GraspTask(Color::kRed));
  VlmDataSummary summary;
  summary.captions = AllCaptionTexts();
  const RenderConfig rc;
  const int views = static_cast<int>(rc.cameras.size());
  const size_t sample_bytes = static_cast<size_t>(views) * rc.height * rc.width * 3;
  VlmDatasetWriter writer(path, summary.captions, views, rc.height, rc.width, VlmDataAttributes(spec), kStateSize);

  // Batches: each thread renders samples t, t+T, ... of the batch into its slot; the calling thread
  // writes the batch in index order (HDF5 is not thread-safe), so the file does not depend on T.
  const int64_t batch = 128;
  std::vector<uint8_t> images(batch * sample_bytes);
  std::vector<std::vector<uint8_t>> labels(batch, std::vector<uint8_t>(kNumCaptions));
  std::vector<std::string> kinds(batch);
  std::vector<std::array<float, kStateSize>> states(batch);
  summary.positives.assign(kNumCaptions, 0);
  struct Worker {
    std::unique_ptr<SceneSampler> sampler;
    std::unique_ptr<Renderer> renderer;
    std::unique_ptr<AppearanceVariety> variety;
  };
  std::vector<Worker> workers(threads);
  // Worker t renders on the same thread for every batch, so its EGL context never changes threads
  // (handing contexts to new threads is what crashed Mesa in the agent's actors, agent/collector.cc).
  WorkerThreads pool(threads);
  ProgressLine progress("vlm-data", spec.progress);
  for (int64_t first = 0; first < spec.pairs; first += batch) {
    const int64_t n = std::min(batch, spec.pairs - first);
    pool.Run([&](int t, const std::atomic<bool>&) {
      Worker& w = workers[t];
      if (!w.sampler) {
        w.sampler = std::make_unique<SceneSampler>(prototype.model(), prototype.config());
        w.renderer = std::make_unique<Renderer>(w.sampler->env().model(), rc, /*slot=*/t);
        if (spec.variety) {
          AppearanceRanges ranges;
          ranges.holder_fraction = spec.holders;
          w.variety = std::make_unique<AppearanceVariety>(w.sampler->env().model(), ranges);
        }
      }
      for (int64_t i = t; i < n; i += threads) {
        const uint64_t index = first + i;
        const SceneKind kind = spec.kind ? *spec.kind : SceneKindFor(spec.seed, index, spec.in_motion);
        const WorldState& s = w.sampler->Sample(kind, DeriveSeed(spec.seed, index));
        const auto truth = CaptionLabels(s);
        states[i] = StateVector(s);
        for (int c = 0; c < kNumCaptions; ++c) labels[i][c] = truth[c];
        kinds[i] = SceneKindName(kind);
        const mjModel* look = w.sampler->env().model();
        const mjData* state = w.sampler->env().data();
        if (w.variety) {
          look = w.variety->Apply(state, DeriveSeed(DeriveSeed(spec.seed, index), 0x10c4));
          state = w.variety->Data();
        }
        const auto views_rgb = w.renderer->Render(look, state);
        for (int v = 0; v < views; ++v) {
          std::memcpy(images.data() + i * sample_bytes + v * views_rgb[v].pixels.size(), views_rgb[v].pixels.data(),
                      views_rgb[v].pixels.size());
        }
      }
    });
    for (int64_t i = 0; i < n; ++i) {
      writer.Append(images.data() + i * sample_bytes, labels[i], states[i].data());
      for (int c = 0; c < kNumCaptions; ++c) summary.positives[c] += labels[i][c];
      ++summary.kind_counts[kinds[i]];
    }
    progress.Update(std::to_string(first + n) + "/" + std::to_string(spec.pairs) + " samples, " +
                    std::to_string(static_cast<int64_t>((first + n) / std::max(progress.Elapsed(), 1e-9))) + " /s");
  }
  writer.Close();
  pool.Run([&](int t, const std::atomic<bool>&) { workers[t].renderer.reset(); });  // freed where current
  summary.pairs = spec.pairs;
  summary.seconds = progress.Elapsed();
  progress.Finish(std::to_string(spec.pairs) + " samples in " + std::to_string(static_cast<int>(summary.seconds)) + " s");
  return summary;
}

bool VlmDatasetMatches(const std::string& path, const VlmDataSpec& spec, std::string* why) {
  auto fail = [&](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return fail("missing");
  try {
    const H5File f = H5File::Open(path);
    // As text, so files that hold seed, pairs and the sizes as text (before numeric attributes) still match.
    auto attr = [&](const std::string& key) { return ReadVlmAttributeText(f, key); };
    if (attr("format") != std::optional<std::string>("lcagent-vlm-data")) return fail("not an lcagent-vlm-data file");
    if (attr("captions") != std::optional<std::string>(Join(AllCaptionTexts(), "\n"))) return fail("different captions");
    for (const auto& [key, want] : VlmDataAttributes(spec)) {
      if (key == "generator") continue;  // a description, not a parameter
      std::optional<std::string> have = attr(key);
      if (!have && key == "kinds") have = "mix";  // files from before `vlm-data --kind` existed
      if (!have && key == "variety") have = "none";  // files from before `vlm-data --variety` existed
      if (!have) return fail("no attribute '" + key + "'");
      if (*have != VlmAttributeText(want)) return fail(key + " " + *have + ", wanted " + VlmAttributeText(want));
    }
    for (const char* ds : {"images", "labels"}) {
      if (!f.HasDataset(ds)) return fail(std::string("no dataset '") + ds + "'");
      const int64_t rows = f.Rows(ds);
      if (rows != spec.pairs) {
        return fail(std::string(ds) + " has " + std::to_string(rows) + " rows, wanted " + std::to_string(spec.pairs) +
                    " (incomplete file?)");
      }
    }
  } catch (const Error& e) {
    return fail(std::string("unreadable: ") + e.what());
  }
  return true;
}

}  // namespace lcagent::vlm
