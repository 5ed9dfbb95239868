#include "agent/bc_probe.h"

#include <random>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agent/task_buffer.h"
#include "core/error.h"
#include "policy/action_grid.h"
#include "temp_dir.h"
#include "error_of.h"

namespace lcagent::agent {
namespace {

using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;
using lcagent::testing::TempDir;

// A buffer of one-step "pick red" prefixes over random scenes, each labelled with a cell within
// 3 cm of red (a grasp somewhere on its top), saved to `path`.
void WritePickBuffer(const std::string& path, int scenes, bool held = false) {
  const policy::ActionGrid grid{32, 0.17};
  TaskBuffer b(8);
  const int g = b.AddGoal({1, 0, 0, 0, 0, 0, 0, 0});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> pos(-0.12, 0.12), off(-0.02, 0.02);
  for (int i = 0; i < scenes; ++i) {
    Episode e;
    std::array<float, kStateSize> s{};
    for (int k : {0, 3, 6, 9}) {
      s[k] = static_cast<float>(pos(rng));
      s[k + 1] = static_cast<float>(pos(rng));
      s[k + 2] = 0.025f;
    }
    s[11] = 0.16f;
    s[12] = held ? 1.0f : 0.0f;
    e.states = {s, s};
    e.truth = {{}, {}};
    e.cells = {grid.CellOf(s[0] + off(rng), s[1] + off(rng))};
    b.AddPrefix(e, 1, g);
  }
  b.Save(path);
}

// A probe of a small mixture policy: `steps` BC steps of 32 samples.
BcProbeConfig SmallProbe(int steps) {
  BcProbeConfig c;
  c.policy.goal_dim = 8, c.policy.width = 32, c.policy.heads = 2, c.policy.head = "mixture";
  c.steps = steps;
  c.bc.batch_size = 32;
  return c;
}

TEST(BcProbeTest, SplitsByPositionAndJudgesPicks) {
  const TempDir tmp;
  const std::string path = tmp / "buffer.safetensors";
  WritePickBuffer(path, 300);
  BcProbeConfig c = SmallProbe(8);
  int calls = 0;
  const BcProbeResult r = RunBcProbe(path, c, [&](int step, const BcProbeResult&) { calls += step > 0; });
  EXPECT_EQ(r.samples, 300);
  EXPECT_GT(r.train_samples, 100);
  EXPECT_GT(r.test_samples, 100);
  EXPECT_EQ(r.train_samples + r.test_samples, 300);  // nothing is held anywhere
  EXPECT_EQ(calls, 4);
  EXPECT_DOUBLE_EQ(r.label_on_object, 1.0);  // every label lies within 3 cm (+ half a cell) of red
  EXPECT_GE(r.test_on_object, 0.0);
  EXPECT_LE(r.test_on_object, 1.0);
  // The same seed gives the same figures.
  const BcProbeResult again = RunBcProbe(path, c);
  EXPECT_EQ(again.loss, r.loss);
  EXPECT_EQ(again.test_on_object, r.test_on_object);
  // Centre labels are on red by construction; judged against green, the buffer's labels are not.
  c.labels = "centre";
  EXPECT_DOUBLE_EQ(RunBcProbe(path, c).label_on_object, 1.0);
  c.labels = "buffer";
  c.object = Color::kGreen;
  EXPECT_LT(RunBcProbe(path, c).label_on_object, 0.2);
}

TEST(BcProbeTest, RefusesBadInput) {
  const TempDir tmp;
  const std::string path = tmp / "buffer.safetensors";
  WritePickBuffer(path, 40);
  BcProbeConfig c = SmallProbe(2);
  c.labels = "nonsense";
  EXPECT_THAT(ErrorOf([&] { RunBcProbe(path, c); }), HasSubstr("labels must be buffer, centre or spread"));
  c.labels = "buffer";
  const std::string held = tmp / "held.safetensors";
  WritePickBuffer(held, 40, true);  // red held throughout: no state to judge a pick in
  EXPECT_THAT(ErrorOf([&] { RunBcProbe(held, c); }), HasSubstr("leaves no nothing-held states in the training half"));
  c.policy.goal_dim = 16;
  EXPECT_THAT(ErrorOf([&] { RunBcProbe(path, c); }), HasSubstr("goals of size 8"));
  EXPECT_THROW(RunBcProbe(tmp / "missing.safetensors", BcProbeConfig{}), Error);
}

}  // namespace
}  // namespace lcagent::agent
