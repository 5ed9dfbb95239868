#include "env/expert.h"

#include <cmath>
#include <limits>

namespace lcagent {
namespace {

Action Above(const WorldState& s, int object) { return {s.objects[object].pos[0], s.objects[object].pos[1]}; }

// The object lying on `support` (directly), or -1.
int Covering(const WorldState& s, int support, const OnTopRule& rule) {
  for (Color c : kAllColors)
    if (ColorIndex(c) != support && IsOnTop(s, c, kAllColors[support], rule)) return ColorIndex(c);
  return -1;
}

// The topmost object of the tower standing on `object` (itself when nothing covers it).
int Top(const WorldState& s, int object, const OnTopRule& rule) {
  for (int guard = 0; guard < kNumColors; ++guard) {
    const int above = Covering(s, object, rule);
    if (above < 0) break;
    object = above;
  }
  return object;
}

Action FreeSpot(const WorldState& s, int held, double half) {
  Action best{};
  double best_clearance = -1;
  for (int i = -1; i <= 1; ++i) {
    for (int j = -1; j <= 1; ++j) {
      const Action a{i * half, j * half};
      double clearance = std::numeric_limits<double>::infinity();
      for (int o = 0; o < kNumColors; ++o) {
        if (o == held) continue;
        clearance = std::min(clearance, std::hypot(s.objects[o].pos[0] - a.x, s.objects[o].pos[1] - a.y));
      }
      if (clearance > best_clearance) best_clearance = clearance, best = a;
    }
  }
  return best;
}

}  // namespace

std::vector<StackStep> ExpertPlacements(const Task& task) {
  if (task.kind == TaskKind::kTripleStack) return {{Color::kRed, Color::kBlue}, {Color::kGreen, Color::kRed}};
  if (task.kind == TaskKind::kGrasp) return {};
  return task.steps;
}

std::optional<Action> ExpertAction(const Task& task, const WorldState& s, const OnTopRule& rule,
                                   double free_spot_half) {
  if (TaskSolved(task, s, rule)) return std::nullopt;
  if (task.kind == TaskKind::kGrasp) {
    const int object = ColorIndex(task.grasp);
    if (s.held == object) return std::nullopt;
    if (s.held != kNothingHeld) return FreeSpot(s, s.held, free_spot_half);
    return Above(s, Top(s, object, rule));
  }
  for (const StackStep& step : ExpertPlacements(task)) {
    if (IsOnTop(s, step.object, step.support, rule)) continue;
    const int object = ColorIndex(step.object), support = ColorIndex(step.support);
    if (s.held == object) {
      // Onto the support, unless something else lies on it now: clear that first.
      if (Covering(s, support, rule) >= 0) return FreeSpot(s, s.held, free_spot_half);
      return Above(s, support);
    }
    if (s.held != kNothingHeld) return FreeSpot(s, s.held, free_spot_half);
    const int over_object = Top(s, object, rule);
    if (over_object != object) return Above(s, over_object);
    const int over_support = Top(s, support, rule);
    if (over_support != support) return Above(s, over_support);
    return Above(s, object);
  }
  return std::nullopt;  // every placement holds but the task does not (cannot happen for valid tasks)
}

}  // namespace lcagent
