#include "core/task.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace lcagent {
namespace {

TEST(TaskTest, ParsesThePapersForms) {
  EXPECT_EQ(ParseTask("Grasp the red object"), GraspTask(Color::kRed));
  EXPECT_EQ(ParseTask("Stack the red object on the blue object"), StackTask(Color::kRed, Color::kBlue));
  EXPECT_EQ(ParseTask("stack the GREEN object on top of the red object."),
            StackTask(Color::kGreen, Color::kRed));
  EXPECT_EQ(ParseTask("  Stack   all three objects "), TripleStackTask());
  const Task seq = ParseTask(
      "Stack the red object on the blue object and then the green object on the red object");
  ASSERT_EQ(seq.kind, TaskKind::kSequence);
  ASSERT_EQ(seq.steps.size(), 2u);
  EXPECT_EQ(seq.steps[0], (StackStep{Color::kRed, Color::kBlue}));
  EXPECT_EQ(seq.steps[1], (StackStep{Color::kGreen, Color::kRed}));
}

TEST(TaskTest, TextRoundTrips) {
  const std::vector<Task> tasks = {
      GraspTask(Color::kBlue), StackTask(Color::kRed, Color::kGreen), TripleStackTask(),
      SequenceTask({{Color::kRed, Color::kBlue}, {Color::kGreen, Color::kRed}})};
  for (const Task& t : tasks) EXPECT_EQ(ParseTask(TaskText(t)), t) << TaskText(t);
  EXPECT_EQ(TaskText(tasks[1]), "Stack the red object on the green object");
}

TEST(TaskTest, RejectsUnknownColourNamingIt) {
  try {
    ParseTask("Grasp the purple object");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("purple"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("accepted forms"), std::string::npos) << e.what();
  }
}

TEST(TaskTest, RejectsMalformedText) {
  for (const char* bad : {"", "   ", "Grasp red", "Stack the red object", "Stack the red object on",
                          "Stack the red object on the blue object and", "Fly to the moon",
                          "Grasp the red object now", "Stack all objects"}) {
    EXPECT_THROW(ParseTask(bad), Error) << "'" << bad << "'";
  }
}

TEST(TaskTest, RejectsSelfStackAndContradictions) {
  EXPECT_THROW(ParseTask("Stack the red object on the red object"), Error);
  // Moving red again undoes step 1.
  EXPECT_THROW(ParseTask("Stack the red object on the blue object and then the red object on the "
                         "green object"),
               Error);
  // Blue is covered by red, so it cannot be moved.
  EXPECT_THROW(ParseTask("Stack the red object on the blue object and then the blue object on the "
                         "green object"),
               Error);
  // Blue is already covered, green cannot go there too.
  EXPECT_THROW(ParseTask("Stack the red object on the blue object and then the green object on the "
                         "blue object"),
               Error);
}

TEST(TaskTest, GoalCaptions) {
  const auto goal = GoalCaptions(ParseTask("Stack the red object on the blue object"));
  ASSERT_EQ(goal.size(), 1u);
  EXPECT_EQ(CaptionText(goal[0]), "The red object is on top of the blue object");
}

}  // namespace
}  // namespace lcagent
