#include "policy/bc_trainer.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "core/error.h"
#include "error_of.h"
#include "nn/state_dict_loader.h"
#include "nn/tensor_file.h"
#include "policy/policy_actor.h"
#include "policy/policy_data.h"
#include "temp_dir.h"

namespace lcagent::policy {
namespace {

using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;

// A small config for the checkpoint tests (fast steps).
PolicyConfig SmallConfig() {
  PolicyConfig c;
  c.goal_dim = 16, c.width = 32, c.heads = 2, c.grid = 12, c.fourier_bands = 4;
  return c;
}

// Runs `n` steps on the seeded batches first_batch, first_batch + 1, ...; returns the last loss.
double Train(BcTrainer& t, int first_batch, int n) {
  double loss = 0.0;
  for (int i = 0; i < n; ++i) {
    const PickBatch b = MakePickBatch(t.net()->config, 64, 1000 + uint64_t(first_batch + i));
    loss = t.Step(b.goals, b.states, b.cells);
  }
  return loss;
}

// The held-out top-1 accuracy within `tolerance` cells of `trainer`'s policy on `batch`.
double HeldOut(BcTrainer& trainer, const PickBatch& batch, int tolerance) {
  torch::NoGradGuard no_grad;
  trainer.net()->eval();
  const torch::Tensor logits = trainer.net()->forward(batch.goals, batch.states);
  trainer.net()->train();
  return CellAccuracy(logits, batch.cells, trainer.net()->config.grid, tolerance);
}

TEST(BcTrainerTest, LearnsToPickTheNamedObject) {
  // Goal "pick red" or "pick blue" (two fixed unit vectors), target = the cell of that cube, on the
  // default architecture (32 x 32 grid of 10.6 mm cells), default BcConfig, batches of 256 fresh
  // random scenes. Training stops once a monitoring set reaches 95% within one cell (checked every
  // 25 steps, at most kMaxSteps); the verdict is on a separate fresh test set.
  const PolicyConfig c;
  BcTrainer trainer(MakePolicyNet(c, 11), BcConfig{});
  constexpr int kMaxSteps = 300, kEvery = 25;
  const PickBatch monitor = MakePickBatch(c, 1000, 555555), test = MakePickBatch(c, 2000, 777777);
  const auto t0 = std::chrono::steady_clock::now();
  double loss = 0.0, train_secs = 0.0;
  int steps = 0;
  while (steps < kMaxSteps) {
    const auto s0 = std::chrono::steady_clock::now();
    const PickBatch b = MakePickBatch(c, 256, uint64_t(steps));
    loss = trainer.Step(b.goals, b.states, b.cells);
    train_secs += std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
    ++steps;
    if (steps % kEvery == 0) {
      const double m = HeldOut(trainer, monitor, 1);
      std::printf("[ info ] step %d loss %.3f monitor within-1 %.3f\n", steps, loss, m);
      if (m >= 0.95) break;
    }
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double exact = HeldOut(trainer, test, 0), near = HeldOut(trainer, test, 1);
  EXPECT_NEAR(trainer.Accuracy(test.goals, test.states, test.cells), exact, 1e-12);
  std::printf("[ info ] BC pick red/blue: %d steps x 256 in %.1f s (%.0f samples/s in Step, %d thread(s)); loss %.3f; "
              "held-out top-1 exact %.3f, within 1 cell %.3f\n",
              steps, secs, steps * 256 / train_secs, torch::get_num_threads(), loss, exact, near);
  EXPECT_GE(near, 0.90);
  EXPECT_EQ(trainer.steps(), steps);
}

TEST(BcTrainerTest, RejectsBadCellsAndNonFiniteLoss) {
  BcTrainer trainer(MakePolicyNet(SmallConfig(), 1), BcConfig{});
  PickBatch b = MakePickBatch(SmallConfig(), 8, 1);
  EXPECT_THAT(ErrorOf([&] { trainer.Step(b.goals, b.states, b.cells.to(torch::kFloat32)); }), HasSubstr("int64"));
  EXPECT_THAT(ErrorOf([&] { trainer.Step(b.goals, b.states, b.cells.narrow(0, 0, 4)); }), HasSubstr("cells"));
  EXPECT_THAT(ErrorOf([&] { trainer.Step(b.goals, b.states, b.cells + 144); }), HasSubstr("[0, 144)"));
  const torch::Tensor before = trainer.net()->goal_proj->weight.clone();
  b.states[0][0] = std::nanf("");
  EXPECT_THAT(ErrorOf([&] { trainer.Step(b.goals, b.states, b.cells); }), HasSubstr("loss is"));
  EXPECT_TRUE(torch::equal(before, trainer.net()->goal_proj->weight));  // nothing applied
  EXPECT_EQ(trainer.steps(), 0);
}

// Sharded steps: the parts' gradients sum to the whole batch's (same step as one shard, up to
// float rounding), the numbers repeat bit for bit, and a bad part changes nothing.
TEST(BcTrainerTest, ShardedStepsMatchOneShardAndRepeat) {
  BcConfig one, two, three;
  two.shards = 2;
  three.shards = 3;
  BcTrainer a(MakePolicyNet(SmallConfig(), 5), one), b(MakePolicyNet(SmallConfig(), 5), two),
      b2(MakePolicyNet(SmallConfig(), 5), two), c(MakePolicyNet(SmallConfig(), 5), three);
  for (int i = 0; i < 5; ++i) {
    const PickBatch batch = MakePickBatch(SmallConfig(), 61, 300 + uint64_t(i));  // 61 rows: unequal parts
    const double la = a.Step(batch.goals, batch.states, batch.cells);
    const double lb = b.Step(batch.goals, batch.states, batch.cells);
    const double lb2 = b2.Step(batch.goals, batch.states, batch.cells);
    const double lc = c.Step(batch.goals, batch.states, batch.cells);
    EXPECT_NEAR(lb, la, 1e-4 * std::max(1.0, la)) << "step " << i;
    EXPECT_NEAR(lc, la, 1e-4 * std::max(1.0, la)) << "step " << i;
    EXPECT_EQ(lb, lb2) << "step " << i << ": two shards are not deterministic";
    if (i == 0) {  // the summed gradient is the whole batch's (compared before Adam amplifies rounding:
                   // the key bias of qkv has an exactly-zero true gradient, so Adam turns noise into steps)
      for (const auto& p : a.net()->named_parameters()) {
        const torch::Tensor g = b.net()->named_parameters()[p.key()].grad();
        ASSERT_EQ(g.defined(), p.value().grad().defined()) << p.key();  // unused ones (cell_bias) have none
        if (g.defined()) {
          EXPECT_TRUE(torch::allclose(p.value().grad(), g, 1e-3, 1e-6)) << p.key();
        }
      }
    }
  }
  for (const auto& p : b.net()->named_parameters()) {
    EXPECT_TRUE(torch::equal(p.value(), b2.net()->named_parameters()[p.key()])) << p.key();
  }
  // A non-finite loss in the second part: no update, no step counted.
  PickBatch bad = MakePickBatch(SmallConfig(), 8, 1);
  bad.states[7][0] = std::nanf("");
  const torch::Tensor before = b.net()->goal_proj->weight.clone();
  EXPECT_THAT(ErrorOf([&] { b.Step(bad.goals, bad.states, bad.cells); }), HasSubstr("loss is"));
  EXPECT_TRUE(torch::equal(before, b.net()->goal_proj->weight));
  EXPECT_EQ(b.steps(), 5);
  // A batch smaller than the shard count still trains (one row per part).
  const PickBatch tiny = MakePickBatch(SmallConfig(), 2, 9);
  EXPECT_TRUE(std::isfinite(c.Step(tiny.goals, tiny.states, tiny.cells)));
  BcConfig none;
  none.shards = 0;
  EXPECT_THAT(ErrorOf([&] { BcTrainer(MakePolicyNet(SmallConfig(), 5), none); }), HasSubstr("shards"));
}

TEST(BcTrainerTest, CheckpointResumesExactly) {
  const lcagent::testing::TempDir dir;
  const std::string path = dir / "bc_resume.safetensors";
  BcTrainer a(MakePolicyNet(SmallConfig(), 21), BcConfig{});
  Train(a, 0, 20);
  a.Save(path);
  const double uninterrupted = Train(a, 20, 20);
  BcTrainer b(MakePolicyNet(SmallConfig(), 99), BcConfig{});  // different initial weights, no Adam state
  b.Load(path);
  EXPECT_EQ(b.steps(), 20);
  const double resumed = Train(b, 20, 20);
  EXPECT_NEAR(resumed, uninterrupted, 1e-6);
  EXPECT_EQ(resumed, uninterrupted) << "not bit-for-bit";
  EXPECT_EQ(b.steps(), 40);
  for (const auto& p : a.net()->named_parameters()) {
    EXPECT_TRUE(torch::equal(p.value(), b.net()->named_parameters()[p.key()])) << p.key();
  }
  // Without the Adam state the continuation differs: the test would catch a lost optimiser.
  {
    BcTrainer tmp(MakePolicyNet(SmallConfig(), 99), BcConfig{});
    tmp.Load(path);
    SavePolicy(path + ".w", tmp.net());
  }
  BcTrainer fresh_adam(LoadPolicy(path + ".w"), BcConfig{});
  EXPECT_NE(Train(fresh_adam, 20, 20), uninterrupted);
}

TEST(BcTrainerTest, PolicyFileRoundTripsAndFeedsAnActor) {
  const lcagent::testing::TempDir dir;
  const std::string path = dir / "policy.safetensors";
  BcTrainer t(MakePolicyNet(SmallConfig(), 5), BcConfig{});
  Train(t, 0, 3);
  SavePolicy(path, t.net());
  PolicyNet loaded = LoadPolicy(path);
  EXPECT_EQ(PolicyConfigToJson(loaded->config), PolicyConfigToJson(SmallConfig()));
  const PickBatch x = MakePickBatch(SmallConfig(), 5, 3);
  const PolicyActor from_file(loaded), from_trainer(t.net());
  EXPECT_TRUE(torch::equal(from_file.Logits(x.goals, x.states), from_trainer.Logits(x.goals, x.states)));
  // A trainer checkpoint also serves as a weights file; a weights file is no trainer checkpoint.
  t.Save(path + ".bc");
  EXPECT_NO_THROW(LoadPolicy(path + ".bc"));
  EXPECT_THAT(ErrorOf([&] { t.Load(path); }), AllOf(HasSubstr(path), HasSubstr("LoadPolicy")));
}

TEST(BcTrainerTest, MismatchedOrTruncatedCheckpointsNameTheFile) {
  const lcagent::testing::TempDir dir;
  const std::string path = dir / "bc_check.safetensors";
  BcTrainer t(MakePolicyNet(SmallConfig(), 5), BcConfig{});
  Train(t, 0, 2);
  t.Save(path);
  // Another architecture.
  PolicyConfig wide = SmallConfig();
  wide.width = 64;
  BcTrainer other(MakePolicyNet(wide, 5), BcConfig{});
  EXPECT_THAT(ErrorOf([&] { other.Load(path); }), AllOf(HasSubstr(path), HasSubstr("config")));
  // Truncated copy.
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string cut = path + ".cut";
  {
    std::ofstream out(cut, std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size() * 2 / 3));
  }
  BcTrainer fresh(MakePolicyNet(SmallConfig(), 6), BcConfig{});
  const torch::Tensor before = fresh.net()->cell_bias.clone();
  EXPECT_THAT(ErrorOf([&] { fresh.Load(cut); }), HasSubstr(cut));
  EXPECT_THAT(ErrorOf([&] { LoadPolicy(cut); }), HasSubstr(cut));
  EXPECT_TRUE(torch::equal(before, fresh.net()->cell_bias));
  EXPECT_EQ(fresh.steps(), 0);
  // A tensor of the wrong shape is named (weights file written for a different grid, same metadata).
  std::vector<std::pair<std::string, torch::Tensor>> tensors = NamedStateTensors(*t.net());
  for (auto& [name, tensor] : tensors)
    if (name == "cell_bias") tensor = torch::zeros({7});
  SaveTensorFile(path + ".bad", tensors,
                 {{"format", "lcagent-policy"}, {"format_version", "1"},
                  {"config", PolicyConfigToJson(SmallConfig()).dump()}});
  EXPECT_THAT(ErrorOf([&] { LoadPolicy(path + ".bad"); }), AllOf(HasSubstr(path + ".bad"), HasSubstr("cell_bias")));
}

// A checkpoint records its head; loading it into a model of the other head names both and the flag.
TEST(BcTrainerTest, ACheckpointOfOneHeadIsRefusedByTheOther) {
  const lcagent::testing::TempDir dir;
  const std::string path = dir / "bc_grid.safetensors";
  PolicyConfig grid = SmallConfig();
  grid.head = "grid";
  BcTrainer g(MakePolicyNet(grid, 5), BcConfig{});
  Train(g, 0, 2);
  g.Save(path);
  BcTrainer pointer(MakePolicyNet(SmallConfig(), 5), BcConfig{});
  EXPECT_THAT(ErrorOf([&] { pointer.Load(path); }),
              AllOf(HasSubstr(path), HasSubstr("grid head"), HasSubstr("pointer head"), HasSubstr("--policy-head grid")));
  // The same head loads, and a weights-only file keeps its head.
  BcTrainer same(MakePolicyNet(grid, 6), BcConfig{});
  same.Load(path);
  EXPECT_EQ(same.steps(), 2);
  SavePolicy(path + ".policy", g.net());
  EXPECT_EQ(LoadPolicy(path + ".policy")->config.head, "grid");
}

// BC with the heads that have no object prior learns the pick task (the full log-softmax over the
// K x K map), on positions it has not seen: the grid head through its Fourier map, the mixture
// head by moving a centre onto the named object.
double PickWithinOneCellAfterBc(const std::string& head) {
  PolicyConfig c = SmallConfig();
  c.head = head;
  BcTrainer trainer(MakePolicyNet(c, 11), BcConfig{});
  const PickBatch test = MakePickBatch(c, 1000, 777777);
  const double before = HeldOut(trainer, test, 1);
  Train(trainer, 0, 300);
  const double after = HeldOut(trainer, test, 1);
  std::printf("[ info ] %s head pick red/blue, 12 x 12 grid: within 1 cell %.3f -> %.3f after 300 steps x 64\n",
              head.c_str(), before, after);
  EXPECT_LT(before, 0.2) << head;
  return after;
}

TEST(BcTrainerTest, GridHeadLearnsToPickTheNamedObject) { EXPECT_GT(PickWithinOneCellAfterBc("grid"), 0.5); }

TEST(BcTrainerTest, MixtureHeadLearnsToPickTheNamedObject) { EXPECT_GT(PickWithinOneCellAfterBc("mixture"), 0.5); }

}  // namespace
}  // namespace lcagent::policy
