#include "env/kind_table.h"

#include <string>

#include "core/error.h"

namespace lcagent {
namespace {

// ---- caption predicates ----

bool GraspingHolds(const WorldState& s, const Caption& c, const OnTopRule&) { return IsGrasping(s, c.object); }
bool OnTopHolds(const WorldState& s, const Caption& c, const OnTopRule& rule) {
  return IsOnTop(s, c.object, c.support, rule);
}

// ---- task kinds ----

bool GraspSolved(const Task& t, const WorldState& s, const OnTopRule&) { return IsGrasping(s, t.grasp); }
std::optional<SplittingLevel> NoLevel(const Task&) { return std::nullopt; }  // dense enough to count

// Every step's relation at once.
bool StepsSolved(const Task& t, const WorldState& s, const OnTopRule& rule) {
  for (const StackStep& step : t.steps)
    if (!IsOnTop(s, step.object, step.support, rule)) return false;
  return true;
}
// Every success first grasps the first step's object.
std::optional<SplittingLevel> GraspFirstObject(const Task& t) {
  const Color first = t.steps.at(0).object;
  return SplittingLevel{[first](const WorldState& s) { return IsGrasping(s, first); },
                        CaptionText(GraspingCaption(first))};
}

// Some tower a-on-b-on-c of all three objects.
bool TripleStackSolved(const Task&, const WorldState& s, const OnTopRule& rule) {
  for (Color a : kAllColors)
    for (Color b : kAllColors)
      for (Color c : kAllColors)
        if (a != b && b != c && a != c && IsOnTop(s, a, b, rule) && IsOnTop(s, b, c, rule)) return true;
  return false;
}
// Every tower's bottom pair stands before the top object arrives.
std::optional<SplittingLevel> AnyPair(const Task&) {
  return SplittingLevel{AnyOnTop, "some object on top of another"};
}

template <class Row, class Kind>
const Row& RowOf(const std::vector<Row>& rows, Kind kind, const char* table) {
  for (const Row& row : rows) {
    if (row.kind == kind) return row;
  }
  throw Error(std::string(table) + " kind " + std::to_string(static_cast<int>(kind)) +
              " has no row in env/kind_table.cc");
}

}  // namespace

const std::vector<CaptionKindEnv>& CaptionKindEnvs() {
  static const std::vector<CaptionKindEnv> rows = {
      {CaptionKind::kGrasping, GraspingHolds},
      {CaptionKind::kOnTop, OnTopHolds},
  };
  return rows;
}

const std::vector<TaskKindEnv>& TaskKindEnvs() {
  static const std::vector<TaskKindEnv> rows = {
      {TaskKind::kGrasp, GraspSolved, NoLevel},
      {TaskKind::kStack, StepsSolved, GraspFirstObject},
      {TaskKind::kTripleStack, TripleStackSolved, AnyPair},
      {TaskKind::kSequence, StepsSolved, GraspFirstObject},
  };
  return rows;
}

const CaptionKindEnv& CaptionKindEnvOf(CaptionKind kind) { return RowOf(CaptionKindEnvs(), kind, "caption"); }

const TaskKindEnv& TaskKindEnvOf(TaskKind kind) { return RowOf(TaskKindEnvs(), kind, "task"); }

}  // namespace lcagent
