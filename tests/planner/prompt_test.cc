#include "planner/prompt.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "planner/plan_parser.h"
#include "planner/template_planner.h"
#include "temp_dir.h"

namespace lcagent {
namespace {

namespace fs = std::filesystem;

// The worked examples of a prompt: ("Task: ..." line, "Sub-goals: ..." line) pairs.
std::vector<std::pair<std::string, std::string>> Examples(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> out;
  std::istringstream in(text);
  std::string line, task;
  while (std::getline(in, line)) {
    if (line.rfind("Task: ", 0) == 0) task = line.substr(6);
    if (line.rfind("Sub-goals: ", 0) == 0 && !task.empty()) out.emplace_back(task, line.substr(11));
  }
  return out;
}

TEST(PromptTest, DefaultPromptHasTheSettingTheRequestAndTwoExamples) {
  const PromptTemplate p = LoadPromptTemplate();
  EXPECT_NE(p.source.find("planner_fewshot.txt"), std::string::npos);
  for (const char* word : {"robot", "basket", "red object", "green object", "blue object", "sub-goals"}) {
    EXPECT_NE(p.text.find(word), std::string::npos) << word;
  }
  const auto examples = Examples(p.text);
  ASSERT_EQ(examples.size(), 2u);
  // Each example's answer is what the template planner would say, and reads back exactly.
  for (const auto& [task, answer] : examples) {
    const ParsedPlan parsed = ParsePlanText(answer);
    EXPECT_TRUE(parsed.Unmapped().empty()) << answer;
    EXPECT_EQ(parsed.Subgoals(), TemplatePlanner().Plan(task).subgoals) << task;
  }
  // The examples differ from the paper's test tasks, so the model has to generalise.
  EXPECT_EQ(p.text.find("Stack all three"), std::string::npos);
}

TEST(PromptTest, RenderFillsTheTaskOnOneLine) {
  const PromptTemplate p = LoadPromptTemplate();
  const std::string r = RenderPrompt(p, "  Stack the red object\non the blue object ");
  EXPECT_EQ(r.find("{instruction}"), std::string::npos);
  EXPECT_NE(r.find("Task: Stack the red object on the blue object\nSub-goals:"), std::string::npos);
  EXPECT_THROW(RenderPrompt(p, " "), Error);
}

TEST(PromptTest, BadTemplatesAreClearErrors) {
  const testing::TempDir tmp;
  const fs::path dir = tmp.path();
  const std::string path = (dir / "p.txt").string();
  std::ofstream(path) << "no placeholder here";
  try {
    LoadPromptTemplate(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("{instruction}"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  std::ofstream(path, std::ios::trunc) << "{instruction} {instruction}";
  EXPECT_THROW(LoadPromptTemplate(path), Error);
  EXPECT_THROW(LoadPromptTemplate((dir / "missing.txt").string()), Error);
}

}  // namespace
}  // namespace lcagent
