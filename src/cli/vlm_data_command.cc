// `lcagent vlm-data`: renders varied scenes from both cameras, labels each with every caption the
// annotator says is true, and writes an HDF5 dataset for the VLM.
#include <memory>
#include <sstream>
#include <thread>

#include "cli/commands.h"
#include "cli/env_options.h"
#include "core/caption.h"
#include "vlm/render_dataset.h"

namespace lcagent::cli {

void AddVlmDataCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    EnvOptions env;
    int64_t pairs = 1000;
    std::string out;
    int threads = std::max(1u, std::thread::hardware_concurrency());
    std::string kind;
    bool variety = false;
    double holders = 0.0;
    double in_motion = 0.0;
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
  sub->add_flag("--variety", opt->variety,
                "Draw 3 in 4 samples with a varied tool (colour, size, primitive shape, a leaning rod), lights and "
                "camera poses, so the VLM learns the cubes rather than the tool's look (never a hand)");
  sub->add_option("--holders", opt->holders,
                  "With --variety: share of the varied samples drawn with a procedural holder in place of the tool "
                  "(a palm-sized plate over the held cube, thick fingers, an arm from any side; never a hand)")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  sub->add_option("--in-motion", opt->in_motion,
                  "Share of the mix drawn as held_in_motion scenes: a moment of a pick and place while the cube is "
                  "held clear of everything (lifting off, carried, lowered towards another)")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    vlm::VlmDataSpec spec;
    spec.variety = opt->variety;
    spec.holders = opt->holders;
    spec.in_motion = opt->in_motion;
    spec.env = opt->env.Config();
    spec.seed = opt->env.seed;
    spec.pairs = opt->pairs;
    if (!opt->kind.empty()) spec.kind = ParseSceneKind(opt->kind);
    spec.threads = opt->threads;
    spec.progress = !global.quiet;
    const vlm::VlmDataSummary summary = vlm::RenderVlmDataset(opt->out, spec);
    const std::vector<std::string>& captions = summary.captions;
    const auto& positives = summary.positives;
    nlohmann::json j = {{"out", opt->out}, {"pairs", opt->pairs}, {"seed", opt->env.seed},
                        {"seconds", summary.seconds}, {"kinds", summary.kind_counts},
                        {"variety", opt->variety}, {"holders", opt->holders}, {"in_motion", opt->in_motion}};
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
