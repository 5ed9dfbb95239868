#include "planner/prompt.h"

#include <fstream>
#include <sstream>

#include "core/assets.h"
#include "core/error.h"
#include "core/text.h"
#include "planner/planner.h"

namespace lcagent {

PromptTemplate LoadPromptTemplate(const std::string& path) {
  PromptTemplate p;
  p.source = path.empty() ? AssetPath(kDefaultPromptAsset) : path;
  std::ifstream in(p.source, std::ios::binary);
  if (!in) {
    throw Error("prompt template '" + p.source + "' cannot be read; pass an existing file with --prompt");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  p.text = ss.str();
  const size_t first = p.text.find(kInstructionPlaceholder);
  if (first == std::string::npos ||
      p.text.find(kInstructionPlaceholder, first + kInstructionPlaceholder.size()) != std::string::npos) {
    throw Error("prompt template '" + p.source + "' must contain '" + std::string(kInstructionPlaceholder) +
                "' exactly once (where the task goes)");
  }
  return p;
}

std::string RenderPrompt(const PromptTemplate& prompt, std::string_view instruction) {
  CheckInstruction(instruction);
  std::string task = Join(SplitWords(instruction), " ");
  std::string out = prompt.text;
  out.replace(out.find(kInstructionPlaceholder), kInstructionPlaceholder.size(), task);
  return out;
}

}  // namespace lcagent
