#include "agent/behaviour.h"

#include <gtest/gtest.h>

namespace lcagent::agent {
namespace {

using State = std::array<float, kStateSize>;

// Red at (0, 0), green at (0.1, 0), blue at (-0.1, 0.05), all on the floor; tool at rest above.
State Scene() {
  State s{};
  s[0] = 0.f, s[1] = 0.f, s[2] = 0.025f;
  s[3] = 0.1f, s[4] = 0.f, s[5] = 0.025f;
  s[6] = -0.1f, s[7] = 0.05f, s[8] = 0.025f;
  s[9] = 0.f, s[10] = 0.f, s[11] = 0.16f;
  return s;
}

State Holding(State s, int c) {
  s[12 + c] = 1.f;
  s[3 * c + 2] = 0.12f;  // lifted under the tool
  s[9] = s[3 * c], s[10] = s[3 * c + 1];
  return s;
}

TEST(ClassifyStep, PicksAndPlaces) {
  const State free = Scene();
  EXPECT_EQ(ClassifyStep(free, free).kind, StepKind::kPickNothing);
  const State green = Holding(free, 1);
  StepOutcome o = ClassifyStep(free, green);
  EXPECT_EQ(o.kind, StepKind::kPick);
  EXPECT_EQ(o.object, 1);

  // Red carried to blue and set on top of it.
  const State red = Holding(free, 0);
  State on_blue = free;
  on_blue[0] = -0.095f, on_blue[1] = 0.052f, on_blue[2] = 0.075f;
  o = ClassifyStep(red, on_blue);
  EXPECT_EQ(o.kind, StepKind::kPlaceOn);
  EXPECT_EQ(o.object, 0);
  EXPECT_EQ(o.target, 2);

  // Set down 1 cm from where it hung: in place; 10 cm away on the floor: elsewhere.
  State dropped = free;
  dropped[0] = 0.01f;
  EXPECT_EQ(ClassifyStep(red, dropped).kind, StepKind::kPlaceInPlace);
  dropped[0] = -0.05f, dropped[1] = -0.09f;
  EXPECT_EQ(ClassifyStep(red, dropped).kind, StepKind::kPlaceElsewhere);
  // Beside blue at the same height is not on it.
  State beside = free;
  beside[0] = -0.1f, beside[1] = 0.0f;
  EXPECT_EQ(ClassifyStep(red, beside).kind, StepKind::kPlaceElsewhere);
}

TEST(CountBehaviour, CountsEpisodesStepsAndFirstPicks) {
  Episode e;
  const State free = Scene(), red = Holding(free, 0);
  State on_blue = free;
  on_blue[0] = -0.1f, on_blue[1] = 0.05f, on_blue[2] = 0.075f;
  e.states = {free, free, red, on_blue};
  e.cells = {0, 1, 2};
  e.reward_step = 3;
  const BehaviourCounts c = CountBehaviour({e, e});
  EXPECT_EQ(c.episodes, 2);
  EXPECT_EQ(c.solved, 2);
  EXPECT_EQ(c.steps, 6);
  EXPECT_EQ(c.pick_nothing, 2);
  EXPECT_EQ(c.picks[0], 2);
  EXPECT_EQ(c.first_picks[0], 2);  // the first step picked nothing
  EXPECT_EQ(c.place_on[0][2], 2);
  EXPECT_EQ(c.picks_total(), 2);
  EXPECT_EQ(c.places_total(), 2);
  EXPECT_NE(FormatBehaviour(c).find("on blue 100.0% (2)"), std::string::npos) << FormatBehaviour(c);
}

}  // namespace
}  // namespace lcagent::agent
