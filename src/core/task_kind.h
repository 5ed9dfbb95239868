// The table of task kinds (core half): per kind how its text parses and prints, its goal captions
// and its decomposition into sub-goal captions. The env half (success predicate, splitting level)
// is env/kind_table.h, keyed by the same TaskKind.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/caption.h"
#include "core/task.h"
#include "core/word_cursor.h"

namespace lcagent {

// One row of the task-kind table.
struct TaskKindSpec {
  TaskKind kind;                                            // the kind (rows are in enum order)
  const char* name;                                         // short name for messages ("grasp")
  const char* form;                                         // text form, X, Y, Z, W standing for colours
  std::vector<std::string_view> head;                       // leading words that select this row's parser
  Task (*parse)(WordCursor& words);                         // reads the words after `head`, validates
  std::string (*text)(const Task& task);                    // the paper's text form
  std::vector<Caption> (*goal_captions)(const Task& task);  // captions true once solved, in task order
  std::vector<Caption> (*decompose)(const Task& task);      // the paper's sub-goal captions, in order
};

// Every task kind. Adding a kind: its TaskKind value, a row here (core/task_kind.cc), a row in
// env/kind_table.cc (success predicate, splitting level), and tests.
const std::vector<TaskKindSpec>& TaskKinds();

// The row of a kind; throws lcagent::Error for a value without a row.
const TaskKindSpec& TaskKindOf(TaskKind kind);

// The row whose head the words start with (the longest head wins: "stack all" over "stack");
// fails through the cursor, naming the command words, when none does.
const TaskKindSpec& TaskKindForWords(const WordCursor& words);

// "accepted forms: 'Grasp the X object', ... (X, Y, Z, W among red, green, blue)", from the rows.
std::string AcceptedTaskForms();

}  // namespace lcagent
