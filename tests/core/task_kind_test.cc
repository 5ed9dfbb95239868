// The task-kind table: every row parses what it prints, and its goal captions and decompositions are
// the ones the code gave before the table (kind by kind, hard-coded here).
#include "core/task_kind.h"

#include <map>

#include <gtest/gtest.h>

#include "core/error.h"

namespace lcagent {
namespace {

constexpr Color R = Color::kRed, G = Color::kGreen, B = Color::kBlue;

// Tasks of every kind; a row without examples here fails EveryRowHasExamples.
std::map<TaskKind, std::vector<Task>> Examples() {
  std::map<TaskKind, std::vector<Task>> out;
  for (Color x : kAllColors) {
    out[TaskKind::kGrasp].push_back(GraspTask(x));
    for (Color y : kAllColors)
      if (x != y) out[TaskKind::kStack].push_back(StackTask(x, y));
  }
  out[TaskKind::kTripleStack].push_back(TripleStackTask());
  out[TaskKind::kSequence] = {SequenceTask({{R, B}, {G, R}}), SequenceTask({{B, G}, {R, B}}),
                              SequenceTask({{G, B}, {R, G}}), SequenceTask({{R, G}, {B, R}})};
  return out;
}

TEST(TaskKindTest, RowsAreInEnumOrderAndFound) {
  const auto& rows = TaskKinds();
  ASSERT_EQ(rows.size(), 4u);
  for (size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(static_cast<size_t>(rows[k].kind), k) << rows[k].name;
    EXPECT_EQ(&TaskKindOf(rows[k].kind), &rows[k]);
    EXPECT_FALSE(rows[k].head.empty()) << rows[k].name;
  }
  EXPECT_THROW(TaskKindOf(static_cast<TaskKind>(99)), Error);
}

TEST(TaskKindTest, EveryRowHasExamples) {
  const auto examples = Examples();
  for (const TaskKindSpec& row : TaskKinds()) {
    ASSERT_TRUE(examples.count(row.kind)) << row.name;
    for (const Task& t : examples.at(row.kind)) EXPECT_EQ(t.kind, row.kind) << TaskText(t);
  }
}

TEST(TaskKindTest, EveryRowRoundTripsThroughItsText) {
  for (const auto& [kind, tasks] : Examples()) {
    for (const Task& t : tasks) {
      const std::string text = TaskText(t);
      EXPECT_EQ(text, TaskKindOf(kind).text(t));
      EXPECT_EQ(ParseTask(text), t) << text;
      EXPECT_EQ(TaskText(ParseTask(text)), text);
    }
  }
}

TEST(TaskKindTest, TextsAreThePapers) {
  EXPECT_EQ(TaskText(GraspTask(G)), "Grasp the green object");
  EXPECT_EQ(TaskText(StackTask(R, B)), "Stack the red object on the blue object");
  EXPECT_EQ(TaskText(TripleStackTask()), "Stack all three objects");
  EXPECT_EQ(TaskText(SequenceTask({{R, B}, {G, R}})),
            "Stack the red object on the blue object and then the green object on the red object");
}

TEST(TaskKindTest, AcceptedFormsAreListedFromTheRows) {
  EXPECT_EQ(AcceptedTaskForms(),
            "accepted forms: 'Grasp the X object', 'Stack the X object on the Y object', "
            "'Stack all three objects', and 'Stack the X object on the Y object and then the Z object "
            "on the W object' (X, Y, Z, W among red, green, blue)");
  try {
    ParseTask("Fly to the moon");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot parse task 'Fly to the moon': expected 'grasp' or 'stack' before 'fly'; " + AcceptedTaskForms());
  }
}

TEST(TaskKindTest, GoalCaptionsAsBefore) {
  EXPECT_EQ(GoalCaptions(GraspTask(B)), (std::vector<Caption>{GraspingCaption(B)}));
  EXPECT_EQ(GoalCaptions(StackTask(G, R)), (std::vector<Caption>{OnTopCaption(G, R)}));
  EXPECT_TRUE(GoalCaptions(TripleStackTask()).empty());
  EXPECT_EQ(GoalCaptions(SequenceTask({{B, G}, {R, B}})),
            (std::vector<Caption>{OnTopCaption(B, G), OnTopCaption(R, B)}));
}

TEST(TaskKindTest, DecompositionsAsBefore) {
  for (Color x : kAllColors) {
    EXPECT_EQ(DecomposeTask(GraspTask(x)), (std::vector<Caption>{GraspingCaption(x)}));
    for (Color y : kAllColors) {
      if (x == y) continue;
      EXPECT_EQ(DecomposeTask(StackTask(x, y)), (std::vector<Caption>{GraspingCaption(x), OnTopCaption(x, y)}));
    }
  }
  const std::vector<Caption> tower = {GraspingCaption(R), OnTopCaption(R, B), GraspingCaption(G),
                                      OnTopCaption(G, R)};
  EXPECT_EQ(DecomposeTask(TripleStackTask()), tower);
  EXPECT_EQ(DecomposeTask(SequenceTask({{R, B}, {G, R}})), tower);
  EXPECT_EQ(DecomposeTask(SequenceTask({{B, G}, {R, B}})),
            (std::vector<Caption>{GraspingCaption(B), OnTopCaption(B, G), GraspingCaption(R), OnTopCaption(R, B)}));
  // A hand-built invalid task is refused, as before.
  Task bad{TaskKind::kSequence, R, {{R, B}, {R, G}}};
  EXPECT_THROW(DecomposeTask(bad), Error);
}

}  // namespace
}  // namespace lcagent
