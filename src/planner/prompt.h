// The few-shot prompt of the LLM backends (paper, appendix "Prompts and outputs of the LLM"): a
// description of the setting, the request to list the sub-goals that solve a task, two worked
// examples, and the task, as a template file with one "{instruction}" placeholder.
#pragma once

#include <string>
#include <string_view>

namespace lcagent {

// A loaded prompt template.
struct PromptTemplate {
  std::string text;    // the template, with exactly one "{instruction}"
  std::string source;  // the file it came from, for errors and logs
};

// The placeholder the instruction replaces.
inline constexpr std::string_view kInstructionPlaceholder = "{instruction}";

// Relative path of the default template inside the asset directory.
inline constexpr const char* kDefaultPromptAsset = "prompts/planner_fewshot.txt";

// Reads a template ("" = the default asset); throws lcagent::Error naming the file when it is
// missing, unreadable, or does not contain the placeholder exactly once.
PromptTemplate LoadPromptTemplate(const std::string& path = "");

// The prompt for one instruction: the placeholder replaced by the trimmed instruction with line
// breaks folded to spaces (so an instruction cannot add lines to the examples). Throws on an empty
// instruction.
std::string RenderPrompt(const PromptTemplate& prompt, std::string_view instruction);

}  // namespace lcagent
