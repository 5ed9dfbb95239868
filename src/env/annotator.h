// The automated annotator and success predicates: pure functions of a WorldState.
#pragma once

#include <vector>

#include "core/caption.h"
#include "core/config_fields.h"
#include "core/task.h"
#include "env/world_state.h"

namespace lcagent {

// Thresholds of the "X on Y" rule (DeepMind RGB-Stacking's SparseStack).
struct OnTopRule {
  double max_horizontal = 0.05;  // |xy(X) - xy(Y)| must be below this (m)
  double min_height = 0.02;      // z(X) - z(Y) must exceed this (m)
};

// The field list of OnTopRule (core/config_fields.h).
template <class V>
void VisitFields(OnTopRule& r, V&& v) {
  v("max_horizontal", r.max_horizontal, "|xy(X) - xy(Y)| must be below this (m)");
  v("min_height", r.min_height, "z(X) - z(Y) must exceed this (m)");
}

// True when `object` rests on `support`: horizontally close, higher, touching it, touching neither
// the basket nor the tool, and not held.
bool IsOnTop(const WorldState& s, Color object, Color support, const OnTopRule& rule = {});

// True when the tool holds `object`.
bool IsGrasping(const WorldState& s, Color object);

// True when a caption holds in a state.
bool CaptionHolds(const WorldState& s, const Caption& c, const OnTopRule& rule = {});

// Every true caption of a state, in AllCaptions() order, in the paper's wording.
std::vector<Caption> TrueCaptions(const WorldState& s, const OnTopRule& rule = {});

// The 9 caption truths as a bit vector in AllCaptions() order (the VLM's labels).
std::array<bool, kNumCaptions> CaptionLabels(const WorldState& s, const OnTopRule& rule = {});

// True when a task is solved: grasp holds X; stacks hold every step's relation at once;
// Triple Stack has some tower a-on-b-on-c of all three objects.
bool TaskSolved(const Task& task, const WorldState& s, const OnTopRule& rule = {});

// Sparse reward: 1 on success, 0 otherwise.
inline double SparseReward(const Task& task, const WorldState& s, const OnTopRule& rule = {}) {
  return TaskSolved(task, s, rule) ? 1.0 : 0.0;
}

}  // namespace lcagent
