// The table of caption kinds (core half): per kind its wording and how many distinct objects it
// names. The 9-caption vocabulary, its order and kNumCaptions all follow from this table; the env
// half (each kind's predicate over a WorldState) is env/kind_table.h.
#pragma once

#include <array>

#include "core/color.h"

namespace lcagent {

// What a caption asserts; the value is the kind's row in kCaptionKinds.
enum class CaptionKind { kGrasping, kOnTop };

// One row of the caption-kind table.
struct CaptionKindSpec {
  CaptionKind kind;     // the kind this row describes (rows are in enum order)
  int arity;            // distinct objects the caption names: 1 (object) or 2 (object, support)
  const char* wording;  // the paper's sentence; "{0}" is the object's colour, "{1}" the support's
};

// Every caption kind. Adding a kind: a row here, its predicate in env/kind_table.cc, tests.
inline constexpr std::array<CaptionKindSpec, 2> kCaptionKinds = {{
    {CaptionKind::kGrasping, 1, "The robot is grasping the {0} object"},
    {CaptionKind::kOnTop, 2, "The {0} object is on top of the {1} object"},
}};

// The row of a kind.
constexpr const CaptionKindSpec& CaptionKindOf(CaptionKind kind) { return kCaptionKinds[static_cast<int>(kind)]; }

// Captions of one kind in the vocabulary: every ordered choice of `arity` distinct colours.
constexpr int CaptionsOfArity(int arity) {
  int n = 1;
  for (int k = 0; k < arity; ++k) n *= kNumColors - k;
  return n;
}

// Where a kind's captions start in the vocabulary (kinds in table order).
constexpr int FirstCaptionOf(CaptionKind kind) {
  int first = 0;
  for (int k = 0; k < static_cast<int>(kind); ++k) first += CaptionsOfArity(kCaptionKinds[k].arity);
  return first;
}

// Number of captions in the vocabulary: 3 grasping + 6 ordered on-top pairs.
inline constexpr int kNumCaptions = FirstCaptionOf(static_cast<CaptionKind>(kCaptionKinds.size() - 1)) +
                                    CaptionsOfArity(kCaptionKinds.back().arity);

}  // namespace lcagent
