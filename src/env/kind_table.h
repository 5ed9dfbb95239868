// The env half of the kind tables (core/caption_kind.h, core/task_kind.h), keyed by the same kinds:
// per caption kind its predicate over a WorldState, per task kind its success predicate and the
// level 1 of the sparseness splitting estimate. Pure functions of the state (no MuJoCo calls).
#pragma once

#include <optional>
#include <vector>

#include "core/caption.h"
#include "core/task.h"
#include "env/annotator.h"
#include "env/sparseness.h"
#include "env/world_state.h"

namespace lcagent {

// The env row of a caption kind.
struct CaptionKindEnv {
  CaptionKind kind;                                                  // the kind (rows in enum order)
  bool (*holds)(const WorldState& s, const Caption& c, const OnTopRule& rule);  // the caption is true
};

// The env row of a task kind.
struct TaskKindEnv {
  TaskKind kind;                                                          // the kind (rows in enum order)
  bool (*solved)(const Task& task, const WorldState& s, const OnTopRule& rule);  // success predicate
  std::optional<SplittingLevel> (*splitting_level)(const Task& task);    // level 1; nullopt: measure directly
};

// Every caption kind's env row. Adding a caption kind: a row here and in core/caption_kind.h.
const std::vector<CaptionKindEnv>& CaptionKindEnvs();

// Every task kind's env row. Adding a task kind: a row here and in core/task_kind.cc.
const std::vector<TaskKindEnv>& TaskKindEnvs();

// The env row of a caption kind; throws lcagent::Error for a kind without one.
const CaptionKindEnv& CaptionKindEnvOf(CaptionKind kind);

// The env row of a task kind; throws lcagent::Error for a kind without one.
const TaskKindEnv& TaskKindEnvOf(TaskKind kind);

}  // namespace lcagent
