// `lcagent bench planner`: greedy tokens/s of the native T5 runtime on a model directory (the T5
// fixture by default) and a FLOPs-scaled estimate for flan-t5-base on this machine.
#include <filesystem>
#include <memory>
#include <sstream>

#include "cli/bench_targets.h"
#include "core/assets.h"
#include "planner/t5_bench.h"

namespace lcagent::cli {
namespace {

nlohmann::json TimingJson(const T5Timing& t) {
  return {{"parameters", t.parameters},         {"encode_s", t.encode_s},
          {"decode_s", t.decode_s},             {"tokens_per_s", t.tokens_per_s},
          {"decode_flops_per_token", t.decode_flops_per_token}, {"encode_flops", t.encode_flops},
          {"decode_gflops_per_s", t.gflops_per_s}};
}

}  // namespace

void AddBenchPlannerTarget(CLI::App& bench, const GlobalOptions& global) {
  auto opt = std::make_shared<T5BenchOptions>();
  // The source tree's fixture: assets/ and ../shared/ are siblings of the checkout.
  opt->model_dir =
      (std::filesystem::path(AssetDir()) / ".." / ".." / "shared" / "fixtures" / "t5").lexically_normal().string();
  CLI::App* sub = bench.add_subcommand("planner", "T5 runtime tokens/s (fixture model) and a flan-t5-base estimate");
  sub->add_option("--model", opt->model_dir, "T5 model directory (config.json + model.safetensors)")->capture_default_str();
  sub->add_option("--src-len", opt->src_len, "Encoder tokens (the few-shot prompt is ~224)")->capture_default_str();
  sub->add_option("--new-tokens", opt->new_tokens, "Greedy steps per run")->capture_default_str();
  sub->add_option("--repeats", opt->repeats, "Timed runs (median reported)")->capture_default_str();
  sub->add_option("--threads", opt->threads, "Torch intra-op threads (0 = default)")->capture_default_str();
  sub->add_flag("--measure-base", opt->measure_base,
                "Also time a random-weight flan-t5-base-sized model (1 GB of RAM, a few seconds)");
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    const T5BenchResult r = BenchT5(*opt);
    nlohmann::json j = {{"model_dir", opt->model_dir},
                        {"src_len", opt->src_len},
                        {"new_tokens", opt->new_tokens},
                        {"threads", r.threads},
                        {"model", TimingJson(r.model)},
                        {"flan_t5_base_estimate",
                         {{"method", "fixture tokens/s x fixture FLOPs per token / base FLOPs per token"},
                          {"tokens_per_s", r.base_tokens_per_s_est},
                          {"encode_s", r.base_encode_s_est},
                          {"plan_s", r.base_plan_s_est}}}};
    if (r.base_measured) j["flan_t5_base_random_weights"] = TimingJson(r.base);
    std::ostringstream h;
    h.precision(4);
    h << "T5 runtime, " << r.threads << " thread(s), " << opt->src_len << " encoder tokens, " << opt->new_tokens
      << " greedy steps (KV cache)\n"
      << "  model " << opt->model_dir << " (" << r.model.parameters << " parameters): " << r.model.tokens_per_s
      << " tokens/s, encode " << r.model.encode_s * 1e3 << " ms, " << r.model.gflops_per_s << " GFLOP/s\n"
      << "  flan-t5-base estimate (FLOPs-scaled): " << r.base_tokens_per_s_est << " tokens/s, encode "
      << r.base_encode_s_est << " s, one plan ~" << r.base_plan_s_est << " s\n";
    if (r.base_measured) {
      h << "  flan-t5-base measured (random weights): " << r.base.tokens_per_s << " tokens/s, encode "
        << r.base.encode_s << " s, " << r.base.gflops_per_s << " GFLOP/s\n";
    }
    PrintResult(global, j, h.str());
  });
}

}  // namespace lcagent::cli
