// The env half of the kind tables: a row for every core row, the predicates as the annotator had
// them, and the sparseness splitting level chosen by task kind (no binary involved).
#include "env/kind_table.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/task_kind.h"
#include "world_states.h"

namespace lcagent {
namespace {

using testing::B;
using testing::G;
using testing::R;
using testing::CubesApart;

// `top` resting squarely on `bottom`.
void Put(WorldState& s, Color top, Color bottom) {
  s.object(top).pos = s.object(bottom).pos;
  s.object(top).pos[2] += 0.05;
  s.object(top).touches_basket = false;
  SetTouching(s, top, bottom);
}

TEST(KindTableTest, EveryCoreRowHasAnEnvRow) {
  ASSERT_EQ(TaskKindEnvs().size(), TaskKinds().size());
  for (const TaskKindSpec& row : TaskKinds()) EXPECT_EQ(TaskKindEnvOf(row.kind).kind, row.kind) << row.name;
  ASSERT_EQ(CaptionKindEnvs().size(), kCaptionKinds.size());
  for (const CaptionKindSpec& row : kCaptionKinds) EXPECT_EQ(CaptionKindEnvOf(row.kind).kind, row.kind);
  EXPECT_THROW(TaskKindEnvOf(static_cast<TaskKind>(99)), Error);
  EXPECT_THROW(CaptionKindEnvOf(static_cast<CaptionKind>(99)), Error);
}

TEST(KindTableTest, CaptionPredicatesAreTheAnnotators) {
  WorldState s = CubesApart();
  Put(s, R, B);
  s.held = ColorIndex(G);
  for (const Caption& c : AllCaptions()) {
    const bool want = c == OnTopCaption(R, B) || c == GraspingCaption(G);
    EXPECT_EQ(CaptionKindEnvOf(c.kind).holds(s, c, {}), want) << CaptionText(c);
    EXPECT_EQ(CaptionHolds(s, c), want) << CaptionText(c);
  }
}

TEST(KindTableTest, SuccessPredicatesByKind) {
  WorldState s = CubesApart();
  EXPECT_FALSE(TaskSolved(GraspTask(R), s));
  s.held = ColorIndex(R);
  EXPECT_TRUE(TaskSolved(GraspTask(R), s));
  EXPECT_FALSE(TaskSolved(GraspTask(G), s));
  s = CubesApart();
  Put(s, R, B);
  EXPECT_TRUE(TaskSolved(StackTask(R, B), s));
  EXPECT_FALSE(TaskSolved(StackTask(B, R), s));
  EXPECT_FALSE(TaskSolved(TripleStackTask(), s));
  EXPECT_FALSE(TaskSolved(SequenceTask({{R, B}, {G, R}}), s));
  Put(s, G, R);
  EXPECT_TRUE(TaskSolved(TripleStackTask(), s));
  EXPECT_TRUE(TaskSolved(SequenceTask({{R, B}, {G, R}}), s));
  EXPECT_FALSE(TaskSolved(SequenceTask({{G, B}, {R, G}}), s));
}

TEST(KindTableTest, SplittingLevelFollowsTheTaskKind) {
  WorldState s = CubesApart();
  const SplittingLevel triple = SplittingLevelFor(TripleStackTask());
  EXPECT_EQ(triple.text, "some object on top of another");
  EXPECT_FALSE(triple.holds(s));
  for (const Task& t : {StackTask(G, B), SequenceTask({{G, B}, {R, G}})}) {
    const SplittingLevel level = SplittingLevelFor(t);
    EXPECT_EQ(level.text, "The robot is grasping the green object") << TaskText(t);
    s.held = ColorIndex(G);
    EXPECT_TRUE(level.holds(s));
    s.held = ColorIndex(R);
    EXPECT_FALSE(level.holds(s));
  }
  s = CubesApart();
  Put(s, B, R);
  EXPECT_TRUE(triple.holds(s));
  try {
    SplittingLevelFor(GraspTask(R));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Grasp the red object"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--method direct"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lcagent
