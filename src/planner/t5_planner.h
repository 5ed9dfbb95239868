// Backend "t5": the paper's setup, FLAN-T5 prompted with the few-shot template, run natively
// (planner/t5_model.h) from a Hugging Face model directory.
#pragma once

#include <memory>
#include <string>

#include "planner/planner.h"
#include "planner/planner_registry.h"

namespace lcagent {

// Files a T5 model directory must hold.
inline constexpr const char* kT5ModelFiles[] = {"config.json", "model.safetensors", "spiece.model"};

// Throws lcagent::Error naming every missing file of a model directory (and the directory).
void CheckT5ModelDir(const std::string& dir);

// FLAN-T5 planner: prompt -> SentencePiece ids -> greedy decoding (KV cache, max_new_tokens) ->
// text -> ParsePlanText. Throws when the output maps onto no sub-goal.
class T5Planner : public Planner {
 public:
  // Loads options.model_dir and the prompt template; throws lcagent::Error on any problem.
  explicit T5Planner(const PlannerOptions& options);
  ~T5Planner() override;

  // Plans one instruction.
  PlanResult Plan(const std::string& instruction) override;
  // "t5".
  std::string Backend() const override { return "t5"; }
  // The absolute model directory.
  std::string Model() const override;

  // The generated text for a raw prompt (no parsing), and the number of generated tokens.
  std::string Generate(const std::string& prompt, int* generated_tokens = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Registry factory for "t5".
std::unique_ptr<Planner> MakeT5Planner(const PlannerOptions& options);

}  // namespace lcagent
