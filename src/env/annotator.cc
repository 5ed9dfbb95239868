#include "env/annotator.h"

#include <cmath>

#include "env/kind_table.h"

namespace lcagent {

bool IsOnTop(const WorldState& s, Color object, Color support, const OnTopRule& rule) {
  if (object == support) return false;
  const ObjectState& x = s.object(object);
  const ObjectState& y = s.object(support);
  const double dx = x.pos[0] - y.pos[0], dy = x.pos[1] - y.pos[1];
  return std::hypot(dx, dy) < rule.max_horizontal && x.pos[2] - y.pos[2] > rule.min_height &&
         x.touches[ColorIndex(support)] && !x.touches_basket && !x.touches_tool &&
         s.held != ColorIndex(object);
}

bool IsGrasping(const WorldState& s, Color object) { return s.held == ColorIndex(object); }

bool CaptionHolds(const WorldState& s, const Caption& c, const OnTopRule& rule) {
  return CaptionKindEnvOf(c.kind).holds(s, c, rule);
}

std::vector<Caption> TrueCaptions(const WorldState& s, const OnTopRule& rule) {
  std::vector<Caption> out;
  for (const Caption& c : AllCaptions())
    if (CaptionHolds(s, c, rule)) out.push_back(c);
  return out;
}

std::array<bool, kNumCaptions> CaptionLabels(const WorldState& s, const OnTopRule& rule) {
  std::array<bool, kNumCaptions> labels{};
  for (int i = 0; i < kNumCaptions; ++i) labels[i] = CaptionHolds(s, AllCaptions()[i], rule);
  return labels;
}

bool TaskSolved(const Task& task, const WorldState& s, const OnTopRule& rule) {
  return TaskKindEnvOf(task.kind).solved(task, s, rule);
}

}  // namespace lcagent
