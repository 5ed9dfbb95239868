// Speed of the native T5 runtime: greedy tokens/s of a model directory, and a FLOPs-scaled
// estimate for flan-t5-base (optionally checked by timing a randomly initialised base-sized model).
#pragma once

#include <string>

namespace lcagent {

// What to measure.
struct T5BenchOptions {
  std::string model_dir;        // config.json + model.safetensors (the tokenizer is not needed)
  int src_len = 224;            // encoder tokens (the few-shot prompt is about this long)
  int new_tokens = 48;          // greedy steps (EOS ignored); a 4-sub-goal answer is ~45 tokens
  int repeats = 5;              // timed runs after one warm-up; the median is reported
  int threads = 0;              // torch intra-op threads; 0 = libtorch's default
  bool measure_base = false;    // also time a random-weight flan-t5-base-sized model
};

// Timings of one model (medians over repeats).
struct T5Timing {
  double encode_s = 0;          // encoder pass over src_len tokens
  double decode_s = 0;          // new_tokens greedy steps (KV cache), encoder excluded
  double tokens_per_s = 0;      // new_tokens / decode_s
  double decode_flops_per_token = 0;
  double encode_flops = 0;
  double gflops_per_s = 0;      // achieved in decoding
  long long parameters = 0;
};

// The figures of `lcagent bench planner`.
struct T5BenchResult {
  T5Timing model;                      // the model directory (the fixture by default)
  double base_tokens_per_s_est = 0;    // model.tokens_per_s x flops(model) / flops(base)
  double base_encode_s_est = 0;        // model.encode_s x encode flops(base) / encode flops(model)
  double base_plan_s_est = 0;          // encode + new_tokens at the estimated rate
  bool base_measured = false;
  T5Timing base;                       // with measure_base: the random-weight base-sized model
  int threads = 0;                     // intra-op threads used
};

// Runs the benchmark; throws lcagent::Error when the model directory is unusable.
T5BenchResult BenchT5(const T5BenchOptions& options);

}  // namespace lcagent
