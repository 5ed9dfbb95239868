// A task crosses MPI as its text: every kind of the task-kind table survives the request.
#include <gtest/gtest.h>

#include "agent/mpi_messages.h"
#include "core/error.h"
#include "core/task.h"

namespace lcagent::agent {
namespace {

TEST(MpiTaskText, EveryKindCrossesAsText) {
  for (const Task& t : {GraspTask(Color::kBlue), StackTask(Color::kGreen, Color::kRed), TripleStackTask(),
                        SequenceTask({{Color::kBlue, Color::kGreen}, {Color::kRed, Color::kBlue}})}) {
    CollectRequest q;
    q.task = t;
    const auto bytes = SerializeCollectRequest(q);
    EXPECT_TRUE(DeserializeCollectRequest(bytes.data(), bytes.size()).task == t) << TaskText(t);
  }
}

TEST(MpiTaskText, AnUnreadableTaskTextIsNamed) {
  CollectRequest q;
  q.task = GraspTask(Color::kRed);
  auto bytes = SerializeCollectRequest(q);
  const std::string text = TaskText(q.task);
  // The text follows the magic (4 bytes) and its length (8 bytes): "Grasp the red object" -> "... rod ...".
  bytes[4 + 8 + text.find("red") + 1] = 'o';
  try {
    DeserializeCollectRequest(bytes.data(), bytes.size());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("collect request"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown colour 'rod'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lcagent::agent
