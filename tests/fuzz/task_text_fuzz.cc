// Fuzz target: an instruction as a user types it: core's ParseTask (core/task.h: the paper's text
// forms, also the MPI request's task) and the template planner's UnderstandInstruction
// (planner/template_planner.h), then DecomposeTask. A task either parses must print
// (TaskText) to a text that parses back to the same task.
#include <cstdint>

#include "core/task.h"
#include "fuzz_common.h"
#include "planner/template_planner.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  const std::string text = fuzz::Text(data, size);
  auto round_trip = [](const Task& task) {
    fuzz::Check(ParseTask(TaskText(task)) == task, "TaskText of a parsed task parses back to it");
    fuzz::Check(!DecomposeTask(task).empty(), "a valid task decomposes into sub-goals");
  };
  fuzz::Refusing([&] { round_trip(ParseTask(text)); });
  fuzz::Refusing([&] { round_trip(UnderstandInstruction(text)); });
  return 0;
}
