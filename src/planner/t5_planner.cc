#include "planner/t5_planner.h"

#include <filesystem>

#include "core/error.h"
#include "planner/plan_parser.h"
#include "planner/prompt.h"
#include "planner/sentencepiece_tokenizer.h"
#include "planner/t5_model.h"

namespace lcagent {

namespace fs = std::filesystem;

void CheckT5ModelDir(const std::string& dir) {
  if (dir.empty()) {
    throw Error("t5 planner: no model directory; pass --model DIR (a Hugging Face FLAN-T5 folder with "
                "config.json, model.safetensors and spiece.model, e.g. google/flan-t5-base)");
  }
  if (!fs::is_directory(dir)) throw Error("t5 planner: model directory '" + dir + "' does not exist");
  std::string missing;
  for (const char* f : kT5ModelFiles) {
    if (!fs::exists(fs::path(dir) / f)) missing += (missing.empty() ? "" : ", ") + std::string(f);
  }
  if (!missing.empty()) {
    throw Error("t5 planner: model directory '" + dir + "' lacks " + missing +
                " (it needs config.json, model.safetensors and spiece.model; sharded checkpoints "
                "must be merged into one model.safetensors)");
  }
}

struct T5Planner::Impl {
  std::string dir;
  T5Config config;
  T5Model model{nullptr};
  std::unique_ptr<SentencePieceTokenizer> tokenizer;
  PromptTemplate prompt;
  int max_new_tokens = 128;
};

T5Planner::T5Planner(const PlannerOptions& options) : impl_(std::make_unique<Impl>()) {
  CheckT5ModelDir(options.model_dir);
  if (options.max_new_tokens <= 0) throw Error("t5 planner: max_new_tokens must be positive");
  Impl& m = *impl_;
  m.dir = fs::absolute(options.model_dir).lexically_normal().string();
  m.max_new_tokens = options.max_new_tokens;
  m.config = ReadT5Config((fs::path(m.dir) / "config.json").string());
  m.tokenizer = std::make_unique<SentencePieceTokenizer>((fs::path(m.dir) / "spiece.model").string());
  if (m.tokenizer->eos_id() != m.config.eos_token_id) {
    throw Error("t5 planner: spiece.model's EOS id " + std::to_string(m.tokenizer->eos_id()) +
                " differs from config.json's eos_token_id " + std::to_string(m.config.eos_token_id) + " in '" +
                m.dir + "'; the tokenizer and the weights come from different models");
  }
  if (m.tokenizer->vocab_size() > m.config.vocab_size) {
    throw Error("t5 planner: spiece.model has " + std::to_string(m.tokenizer->vocab_size()) +
                " pieces but the model only " + std::to_string(m.config.vocab_size) + " embeddings in '" + m.dir + "'");
  }
  m.model = T5Model(m.config);
  LoadT5Weights(m.model, (fs::path(m.dir) / "model.safetensors").string());
  m.model->eval();
  m.prompt = LoadPromptTemplate(options.prompt_path);
}

T5Planner::~T5Planner() = default;

std::string T5Planner::Model() const { return impl_->dir; }

std::string T5Planner::Generate(const std::string& prompt, int* generated_tokens) {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  const std::vector<int64_t> ids = m.tokenizer->Encode(prompt);
  const torch::Tensor input = torch::tensor(ids, torch::kLong).unsqueeze(0);
  const torch::Tensor mask = torch::ones_like(input);
  const T5GreedyOutput out = m.model->GreedyDecode(input, mask, m.max_new_tokens);
  const torch::Tensor row = out.ids[0].slice(0, 1).contiguous();  // drop the start token
  std::vector<int64_t> gen(row.data_ptr<int64_t>(), row.data_ptr<int64_t>() + row.numel());
  if (generated_tokens) *generated_tokens = static_cast<int>(gen.size());
  return m.tokenizer->Decode(gen);
}

PlanResult T5Planner::Plan(const std::string& instruction) {
  CheckInstruction(instruction);
  PlanResult r;
  r.raw_text = Generate(RenderPrompt(impl_->prompt, instruction));
  const ParsedPlan parsed = ParsePlanText(r.raw_text);
  r.subgoals = parsed.Subgoals();
  r.unmapped = parsed.Unmapped();
  r.backend = Backend();
  r.model = Model();
  if (r.subgoals.empty()) {
    throw Error("t5 planner: the output of '" + impl_->dir + "' maps onto no sub-goal: \"" + r.raw_text +
                "\"; check that the directory holds an instruction-tuned model such as flan-t5-base, or "
                "use --planner template");
  }
  return r;
}

std::unique_ptr<Planner> MakeT5Planner(const PlannerOptions& options) { return std::make_unique<T5Planner>(options); }

}  // namespace lcagent
