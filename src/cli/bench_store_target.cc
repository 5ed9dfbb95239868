// `lcagent bench store`: reading the lifelong store back for a new task, per embedding source.
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "agent/store_bench.h"
#include "cli/bench_targets.h"
#include "cli/commands.h"
#include "vlm/shipped_vlms.h"

namespace lcagent::cli {

void AddBenchStoreTarget(CLI::App& bench, const GlobalOptions& global) {
  auto opt = std::make_shared<agent::StoreBenchConfig>();
  opt->dir = "out/bench_store";
  CLI::App* sub = bench.add_subcommand(
      "store", "Lifelong store: observations scored per second from the cache, from stored images and from "
               "re-rendered states; bytes per stored step with and without images");
  sub->add_option("--dir", opt->dir, "Where the bench stores are built (kept and reused by the next run)")
      ->capture_default_str();
  sub->add_option("--observations", opt->observations, "Observations of the store the cache is measured on")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--image-observations", opt->image_observations, "Observations of the store with images")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--render-observations", opt->render_observations, "Observations re-rendered from physics states")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--actors", opt->actors, "Actor threads while building the stores")->capture_default_str();
  sub->add_option("--vlm", opt->vlm_dir, "VLM model directory or shipped name (" + vlm::ShippedVlmNames() + "; default: embedded)");
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    const nlohmann::json j = agent::RunStoreBench(*opt, [&](const std::string& s) { spdlog::info("{}", s); });
    auto rate = [&](const char* k) { return j[k]["observations_per_s"].get<double>(); };
    const auto& st = j["storage"];
    PrintResult(global, j,
                fmt::format("bench store ({} observations in the cache store)\n"
                            "  score from the cache     {:>10.0f} obs/s  ({} obs in {:.3f} s, I/O included)\n"
                            "  re-embed stored images   {:>10.0f} obs/s\n"
                            "  re-render stored states  {:>10.0f} obs/s  (render + embed)\n"
                            "  env predicate (states)   {:>10.0f} obs/s\n"
                            "  full extraction from the cache: {:.2f} s (read {:.2f}, predicate {:.2f}, relabel {:.2f})\n"
                            "  bytes per step: {:.0f} without images ({:.0f} raw, {:.1f}x), {:.0f} with images ({:.0f} raw, {:.1f}x)\n",
                            j["cache_scoring"]["observations"].get<int64_t>(), rate("cache_scoring"),
                            j["cache_scoring"]["observations"].get<int64_t>(), j["cache_scoring"]["seconds"].get<double>(),
                            rate("re_embed_from_images"), rate("re_render_from_states"), rate("predicate_from_states"),
                            j["extraction_from_cache"]["seconds"]["total"].get<double>(),
                            j["extraction_from_cache"]["seconds"]["read"].get<double>(),
                            j["extraction_from_cache"]["seconds"]["predicate"].get<double>(),
                            j["extraction_from_cache"]["seconds"]["relabel"].get<double>(),
                            st["without_images"]["bytes_per_step"].get<double>(),
                            st["without_images"]["raw_bytes_per_step"].get<double>(),
                            st["without_images"]["compression"].get<double>(),
                            st["with_images"]["bytes_per_step"].get<double>(),
                            st["with_images"]["raw_bytes_per_step"].get<double>(),
                            st["with_images"]["compression"].get<double>()));
  });
}

}  // namespace lcagent::cli
