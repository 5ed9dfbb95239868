#include "agent/behaviour.h"

#include <cmath>

#include <fmt/format.h>

namespace lcagent::agent {
namespace {

int HeldObject(const std::array<float, kStateSize>& s) {
  for (int c = 0; c < kNumColors; ++c) {
    if (s[12 + c] > 0.5f) return c;
  }
  return -1;
}

double DistanceXy(const std::array<float, kStateSize>& a, int ia, const std::array<float, kStateSize>& b, int ib) {
  return std::hypot(a[3 * ia] - b[3 * ib], a[3 * ia + 1] - b[3 * ib + 1]);
}

std::string Share(int64_t n, int64_t total) {
  return total ? fmt::format("{:5.1f}% ({})", 100.0 * n / total, n) : std::string("-");
}

}  // namespace

StepOutcome ClassifyStep(const std::array<float, kStateSize>& before, const std::array<float, kStateSize>& after) {
  StepOutcome o;
  const int held = HeldObject(before);
  if (held < 0) {
    o.object = HeldObject(after);
    o.kind = o.object < 0 ? StepKind::kPickNothing : StepKind::kPick;
    return o;
  }
  o.object = held;
  for (int d = 0; d < kNumColors; ++d) {
    if (d == held) continue;
    if (DistanceXy(after, held, after, d) < 0.025 && after[3 * held + 2] - after[3 * d + 2] > 0.03) {
      o.kind = StepKind::kPlaceOn;
      o.target = d;
      return o;
    }
  }
  o.kind = DistanceXy(after, held, before, held) < kInPlaceRadius ? StepKind::kPlaceInPlace : StepKind::kPlaceElsewhere;
  return o;
}

int64_t BehaviourCounts::picks_total() const {
  int64_t n = 0;
  for (int64_t p : picks) n += p;
  return n;
}

int64_t BehaviourCounts::places_of(int object) const {
  int64_t n = place_in_place[object] + place_elsewhere[object];
  for (int64_t p : place_on[object]) n += p;
  return n;
}

int64_t BehaviourCounts::places_total() const {
  int64_t n = 0;
  for (int c = 0; c < kNumColors; ++c) n += places_of(c);
  return n;
}

BehaviourCounts CountBehaviour(const std::vector<Episode>& episodes) {
  BehaviourCounts c;
  for (const Episode& e : episodes) {
    ++c.episodes;
    c.solved += e.solved();
    for (size_t t = 0; t + 1 < e.states.size(); ++t) {
      ++c.steps;
      const StepOutcome o = ClassifyStep(e.states[t], e.states[t + 1]);
      if (t == 0) ++c.first_picks[o.kind == StepKind::kPick ? o.object + 1 : 0];
      switch (o.kind) {
        case StepKind::kPickNothing: ++c.pick_nothing; break;
        case StepKind::kPick: ++c.picks[o.object]; break;
        case StepKind::kPlaceOn: ++c.place_on[o.object][o.target]; break;
        case StepKind::kPlaceInPlace: ++c.place_in_place[o.object]; break;
        case StepKind::kPlaceElsewhere: ++c.place_elsewhere[o.object]; break;
      }
    }
  }
  return c;
}

std::string FormatBehaviour(const BehaviourCounts& c) {
  const int64_t picks = c.picks_total() + c.pick_nothing, places = c.places_total();
  std::string s = fmt::format("{} episodes, {} solved ({:.0f}%), {} steps: {} pick attempts, {} places\n", c.episodes,
                              c.solved, c.episodes ? 100.0 * c.solved / c.episodes : 0.0, c.steps, picks, places);
  s += fmt::format("  picks:  nothing {}", Share(c.pick_nothing, picks));
  for (Color col : kAllColors) s += fmt::format(" | {} {}", ColorName(col), Share(c.picks[ColorIndex(col)], picks));
  s += fmt::format("\n  first step: nothing {}", Share(c.first_picks[0], c.episodes));
  for (Color col : kAllColors) s += fmt::format(" | {} {}", ColorName(col), Share(c.first_picks[ColorIndex(col) + 1], c.episodes));
  s += "\n";
  for (Color col : kAllColors) {
    const int i = ColorIndex(col);
    const int64_t n = c.places_of(i);
    if (n == 0) continue;
    s += fmt::format("  places of {}:", ColorName(col));
    for (Color on : kAllColors) {
      if (on != col) s += fmt::format(" on {} {} |", ColorName(on), Share(c.place_on[i][ColorIndex(on)], n));
    }
    s += fmt::format(" elsewhere {} | back in place {}\n", Share(c.place_elsewhere[i], n), Share(c.place_in_place[i], n));
  }
  return s;
}

}  // namespace lcagent::agent
