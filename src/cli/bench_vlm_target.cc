// `lcagent bench vlm`: image embedding throughput (batch 1 and 256) and training throughput.
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include <spdlog/spdlog.h>

#include "cli/bench_targets.h"
#include "vlm/vlm_bench.h"

namespace lcagent::cli {

void AddBenchVlmTarget(CLI::App& bench, const GlobalOptions& global) {
  auto opt = std::make_shared<vlm::VlmBenchConfig>();
  CLI::App* sub = bench.add_subcommand("vlm", "VLM images/s embedded (batch 1 and 256) and training samples/s");
  sub->add_option("--model", opt->model_dir, "Bench this model directory (default: random default-size model)");
  sub->add_option("--seconds", opt->seconds, "Seconds per measurement")->capture_default_str();
  sub->add_option("--batch", opt->large_batch, "Images per call for the batched figure")->capture_default_str();
  sub->add_option("--train-batch", opt->train_batch, "Images per training step")->capture_default_str();
  sub->add_option("--threads", opt->threads, "Torch intra-op threads (0: libtorch default)")->capture_default_str();
  sub->add_option("--seed", opt->seed, "Seed of the random weights and inputs")->capture_default_str();
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    spdlog::info("{:.1f} s per measurement...", opt->seconds);
    const vlm::VlmBenchResult r = vlm::RunVlmBench(*opt);
    const nlohmann::json j = {{"threads", r.threads},
                              {"parameters", r.parameters},
                              {"images_per_s_batch1", r.images_per_s_batch1},
                              {"batch", opt->large_batch},
                              {"images_per_s_batch", r.images_per_s_large},
                              {"train_batch", opt->train_batch},
                              {"train_samples_per_s", r.train_samples_per_s},
                              {"caption_embeds_per_s", r.text_embeds_per_s}};
    PrintResult(global, j,
                fmt::format("vlm ({} parameters, {} threads): {:.1f} images/s at batch 1, {:.1f} images/s at batch {}, "
                            "{:.1f} training samples/s at batch {}, {:.0f} caption embeddings/s\n",
                            r.parameters, r.threads, r.images_per_s_batch1, r.images_per_s_large, opt->large_batch,
                            r.train_samples_per_s, opt->train_batch, r.text_embeds_per_s));
  });
}

}  // namespace lcagent::cli
