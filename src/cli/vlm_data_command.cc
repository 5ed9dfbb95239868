// `lcagent vlm-data`: renders varied scenes from both cameras, labels each with every caption the
// annotator says is true, and writes an HDF5 dataset for the VLM.
#include <cstring>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include "cli/commands.h"
#include "cli/env_options.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/rng.h"
#include "env/annotator.h"
#include "env/renderer.h"
#include "env/scene_sampler.h"
#include "vlm/vlm_dataset.h"

namespace lcagent::cli {

void AddVlmDataCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    EnvOptions env;
    int64_t pairs = 1000;
    std::string out;
    int threads = std::max(1u, std::thread::hardware_concurrency());
    std::string kind;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("vlm-data", "Render labelled scenes (both cameras + true captions) into an HDF5 dataset");
  opt->env.Add(*sub, false);
  sub->add_option("--pairs", opt->pairs, "Number of samples (each: 2 views, 9 caption labels)")->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--out", opt->out, "Output .h5 file")->required();
  sub->add_option("--threads", opt->threads, "Parallel renderers")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--kind", opt->kind,
                  "Only this scene kind (e.g. random_policy: states a random policy visits); default: the mix");
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    const StackEnvConfig cfg = opt->env.Config();
    const std::optional<SceneKind> only =
        opt->kind.empty() ? std::nullopt : std::optional<SceneKind>(ParseSceneKind(opt->kind));
    StackEnv prototype(cfg, GraspTask(Color::kRed));
    std::vector<std::string> captions;
    for (const Caption& c : AllCaptions()) captions.push_back(CaptionText(c));
    const RenderConfig rc;
    const int views = static_cast<int>(rc.cameras.size());
    const size_t sample_bytes = static_cast<size_t>(views) * rc.height * rc.width * 3;
    std::map<std::string, std::string> attrs = {
        {"seed", std::to_string(opt->env.seed)},
        {"pairs", std::to_string(opt->pairs)},
        {"scene", cfg.scene_path.empty() ? "assets/stack_scene.xml" : cfg.scene_path},
        {"workspace_half", std::to_string(cfg.workspace_half)},
        {"spawn_half", std::to_string(cfg.spawn_half)},
        {"cameras", "front_left,front_right"},
        {"kinds", opt->kind.empty() ? "mix" : opt->kind},
        {"generator", "lcagent vlm-data (SceneSampler: scripted scenes + random policy, annotator labels)"}};
    vlm::VlmDatasetWriter writer(opt->out, captions, views, rc.height, rc.width, attrs);

    // Batches: each thread renders samples t, t+T, ... of the batch into its slot; the main thread
    // writes the batch in index order, so the file does not depend on the thread count.
    const int64_t batch = 128;
    std::vector<uint8_t> images(batch * sample_bytes);
    std::vector<std::vector<uint8_t>> labels(batch, std::vector<uint8_t>(kNumCaptions));
    std::vector<std::string> kinds(batch);
    std::array<int64_t, kNumCaptions> positives{};
    std::map<std::string, int64_t> kind_counts;
    struct Worker {
      std::unique_ptr<SceneSampler> sampler;
      std::unique_ptr<Renderer> renderer;
    };
    std::vector<Worker> workers(opt->threads);
    ProgressLine progress("vlm-data");
    for (int64_t first = 0; first < opt->pairs; first += batch) {
      const int64_t n = std::min(batch, opt->pairs - first);
      RunParallel(opt->threads, [&](int t, const std::atomic<bool>&) {
        Worker& w = workers[t];
        if (!w.sampler) {
          w.sampler = std::make_unique<SceneSampler>(prototype.model(), prototype.config());
          w.renderer = std::make_unique<Renderer>(w.sampler->env().model(), rc);
        }
        for (int64_t i = t; i < n; i += opt->threads) {
          const uint64_t index = first + i;
          const SceneKind kind = only ? *only : SceneKindFor(opt->env.seed, index);
          const WorldState& s = w.sampler->Sample(kind, DeriveSeed(opt->env.seed, index));
          const auto truth = CaptionLabels(s);
          for (int c = 0; c < kNumCaptions; ++c) labels[i][c] = truth[c];
          kinds[i] = SceneKindName(kind);
          const auto views_rgb = w.renderer->Render(w.sampler->env().model(), w.sampler->env().data());
          for (int v = 0; v < views; ++v) {
            std::memcpy(images.data() + i * sample_bytes + v * views_rgb[v].pixels.size(),
                        views_rgb[v].pixels.data(), views_rgb[v].pixels.size());
          }
        }
        w.renderer->Release();  // the next batch runs on a new thread
      });
      for (int64_t i = 0; i < n; ++i) {
        writer.Append(images.data() + i * sample_bytes, labels[i]);
        for (int c = 0; c < kNumCaptions; ++c) positives[c] += labels[i][c];
        ++kind_counts[kinds[i]];
      }
      progress.Update(std::to_string(first + n) + "/" + std::to_string(opt->pairs) + " samples, " +
                      Sci((first + n) / progress.Elapsed()) + " /s");
    }
    writer.Close();
    progress.Finish(std::to_string(opt->pairs) + " samples in " + Sci(progress.Elapsed()) + " s");
    nlohmann::json j = {{"out", opt->out}, {"pairs", opt->pairs}, {"seed", opt->env.seed},
                        {"seconds", progress.Elapsed()}, {"kinds", kind_counts}};
    std::ostringstream human;
    human << "wrote " << opt->pairs << " samples (2 views of 128x128, 9 labels) to " << opt->out << "\npositives per caption:\n";
    for (int c = 0; c < kNumCaptions; ++c) {
      j["positives"][captions[c]] = positives[c];
      human << "  " << positives[c] << "  " << captions[c] << "\n";
      if (positives[c] == 0) {
        human << "  (warning: no positive for this caption; use more --pairs)\n";
      }
    }
    PrintResult(global, j, human.str());
  });
}

}  // namespace lcagent::cli
