// What a policy's actions did, read from the state vectors before and after each env step: a
// pick that grasped an object (which one) or nothing, a place that set the held object on another
// object, on the basket floor elsewhere, or back where it was picked up. Pure functions on
// Episode states (no MuJoCo, no torch), for `lcagent eval` and for diagnosing exploration.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "agent/episode.h"
#include "core/color.h"

namespace lcagent::agent {

// Outcome of one env step.
enum class StepKind {
  kPickNothing,  // the tool came up empty
  kPick,         // grasped `object`
  kPlaceOn,      // set `object` down on top of `target`
  kPlaceInPlace, // set `object` down within kInPlaceRadius of where it hung from the tool: a wasted step
  kPlaceElsewhere,  // set `object` down anywhere else (the basket floor, or a slide off another object)
};

struct StepOutcome {
  StepKind kind = StepKind::kPickNothing;
  int object = -1;  // ColorIndex of the picked or placed object
  int target = -1;  // ColorIndex of the object it was placed on (kPlaceOn)
};

// A placed object counts as "in place" when it lands within this xy distance of where it hung (m).
inline constexpr double kInPlaceRadius = 0.02;

// Classifies the step from s_t to s_{t+1} (StateVector layout). A placed object is "on" another
// when its centre lies within one cube half-width (2.5 cm) of the other's in xy and at least 3 cm
// above it.
StepOutcome ClassifyStep(const std::array<float, kStateSize>& before, const std::array<float, kStateSize>& after);

// Counts over many episodes.
struct BehaviourCounts {
  int64_t episodes = 0, solved = 0, steps = 0;
  int64_t pick_nothing = 0;
  std::array<int64_t, kNumColors> picks{};                          // picks[c]: grasps of object c
  std::array<int64_t, kNumColors + 1> first_picks{};                // the first step's: nothing, red, green, blue
  std::array<std::array<int64_t, kNumColors>, kNumColors> place_on{};  // place_on[c][d]: c set on d
  std::array<int64_t, kNumColors> place_in_place{}, place_elsewhere{};   // per placed object
  int64_t picks_total() const;
  int64_t places_of(int object) const;  // places of the held object `object` (ColorIndex), all outcomes
  int64_t places_total() const;
};

BehaviourCounts CountBehaviour(const std::vector<Episode>& episodes);

// A human-readable table of the counts (shares of picks and of places), one line per row.
std::string FormatBehaviour(const BehaviourCounts& c);

}  // namespace lcagent::agent
