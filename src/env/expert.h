// The scripted demonstrator of the imitation videos: it knows the state and carries out a task's
// placements in order, picking each object at its centre and placing it on its support's centre.
// Pure functions of a WorldState (no MuJoCo), so every branch is tested on hand-built states.
#pragma once

#include <optional>
#include <vector>

#include "core/task.h"
#include "env/annotator.h"
#include "env/stack_env.h"
#include "env/world_state.h"

namespace lcagent {

// The placements the expert makes for a task, in order: a stack's or a composition's steps, and
// for Triple Stack the planner's canonical tower (red on blue, then green on red; DecomposeTask),
// so a demonstration shows exactly the plan's sub-goals. A grasp task has none.
std::vector<StackStep> ExpertPlacements(const Task& task);

// The expert's next action in state `s`, or nullopt when there is nothing left to do (the task is
// solved, or for a grasp task the object is held). For the first placement that does not hold:
// holding its object, place on the support; holding anything else, set it down on the point of a
// 3 x 3 grid over [-free_spot_half, free_spot_half]^2 farthest from the other objects; holding nothing, pick whatever covers the object
// (or its support), else the object itself.
std::optional<Action> ExpertAction(const Task& task, const WorldState& s, const OnTopRule& rule = {},
                                   double free_spot_half = 0.12);

}  // namespace lcagent
