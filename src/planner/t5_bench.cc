#include "planner/t5_bench.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <vector>

#include "core/error.h"
#include "core/stats.h"
#include "planner/t5_model.h"

namespace lcagent {
namespace {

using Clock = std::chrono::steady_clock;

T5Timing Time(T5Model& model, const T5BenchOptions& o) {
  torch::NoGradGuard no_grad;
  model->eval();
  const T5Config& c = model->config;
  // Ids 3.. avoid pad and EOS; the values do not change the cost.
  const torch::Tensor ids = torch::arange(o.src_len, torch::kLong).remainder(c.vocab_size - 3).add(3).unsqueeze(0);
  const torch::Tensor mask = torch::ones_like(ids);
  std::vector<double> enc_s, dec_s;
  for (int r = 0; r <= o.repeats; ++r) {  // run 0 is the warm-up
    auto t0 = Clock::now();
    const torch::Tensor enc = model->Encode(ids, mask);
    auto t1 = Clock::now();
    const T5GreedyOutput out = model->GreedyDecodeFrom(enc, mask, o.new_tokens, false, /*stop_at_eos=*/false);
    auto t2 = Clock::now();
    if (out.ids.size(1) != o.new_tokens + 1) throw Error("bench: decoding stopped early");
    if (r == 0) continue;
    enc_s.push_back(std::chrono::duration<double>(t1 - t0).count());
    dec_s.push_back(std::chrono::duration<double>(t2 - t1).count());
  }
  T5Timing t;
  t.encode_s = ComputeSpread(enc_s).median;
  t.decode_s = ComputeSpread(dec_s).median;
  t.tokens_per_s = o.new_tokens / t.decode_s;
  double flops = 0;
  for (int p = 0; p < o.new_tokens; ++p) flops += T5DecodeStepFlops(c, o.src_len, p);
  t.decode_flops_per_token = flops / o.new_tokens;
  t.encode_flops = T5EncodeFlops(c, o.src_len);
  t.gflops_per_s = flops / t.decode_s / 1e9;
  t.parameters = T5ParameterCount(c);
  return t;
}

}  // namespace

T5BenchResult BenchT5(const T5BenchOptions& o) {
  if (o.src_len < 1 || o.new_tokens < 1 || o.repeats < 1) throw Error("bench planner: sizes and repeats must be positive");
  namespace fs = std::filesystem;
  for (const char* f : {"config.json", "model.safetensors"}) {
    if (!fs::exists(fs::path(o.model_dir) / f)) {
      throw Error("bench planner: '" + (fs::path(o.model_dir) / f).string() +
                  "' not found; pass --model DIR (default: the T5 fixture, ../shared/fixtures/t5)");
    }
  }
  if (o.threads > 0) torch::set_num_threads(o.threads);
  T5BenchResult r;
  r.threads = torch::get_num_threads();
  T5Model model(ReadT5Config((fs::path(o.model_dir) / "config.json").string()));
  LoadT5Weights(model, (fs::path(o.model_dir) / "model.safetensors").string());
  r.model = Time(model, o);
  const T5Config base;  // flan-t5-base
  double base_flops = 0;
  for (int p = 0; p < o.new_tokens; ++p) base_flops += T5DecodeStepFlops(base, o.src_len, p);
  base_flops /= o.new_tokens;
  r.base_tokens_per_s_est = r.model.tokens_per_s * r.model.decode_flops_per_token / base_flops;
  r.base_encode_s_est = r.model.encode_s * T5EncodeFlops(base, o.src_len) / r.model.encode_flops;
  r.base_plan_s_est = r.base_encode_s_est + o.new_tokens / r.base_tokens_per_s_est;
  if (o.measure_base) {
    T5Model big(base);  // random weights: the cost does not depend on their values
    T5BenchOptions bo = o;
    bo.repeats = std::min(o.repeats, 2);
    r.base = Time(big, bo);
    r.base_measured = true;
  }
  return r;
}

}  // namespace lcagent
