#include "policy/policy_net.h"

#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "core/error.h"
#include "error_of.h"
#include "policy/policy_actor.h"
#include "policy/policy_data.h"

namespace lcagent::policy {
namespace {

using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;

std::array<float, kPolicyStateSize> Row(const torch::Tensor& states, int64_t i) {
  std::array<float, kPolicyStateSize> s{};
  for (int j = 0; j < kPolicyStateSize; ++j) s[static_cast<std::size_t>(j)] = states[i][j].item<float>();
  return s;
}

TEST(PolicyConfigTest, JsonRoundTrip) {
  PolicyConfig c;
  c.goal_dim = 32, c.width = 48, c.layers = 3, c.heads = 6, c.grid = 20, c.workspace_half = 0.15, c.fourier_bands = 5;
  const PolicyConfig r = PolicyConfigFromJson(nlohmann::json::parse(PolicyConfigToJson(c).dump()), "test");
  EXPECT_EQ(PolicyConfigToJson(r), PolicyConfigToJson(c));
  EXPECT_EQ(r.heads, 6);
  EXPECT_DOUBLE_EQ(r.workspace_half, 0.15);
  // Absent keys keep the defaults.
  EXPECT_EQ(PolicyConfigFromJson(nlohmann::json::object(), "empty").grid, 32);
}

TEST(PolicyConfigTest, UnknownKeyWrongTypeAndInvalidValuesThrow) {
  EXPECT_THAT(ErrorOf([] { PolicyConfigFromJson({{"width", 64}, {"widht", 32}}, "cfg.json"); }),
              AllOf(HasSubstr("cfg.json"), HasSubstr("unknown key \"widht\"")));
  EXPECT_THAT(ErrorOf([] { PolicyConfigFromJson({{"grid", "32"}}, "cfg.json"); }), HasSubstr("\"grid\""));
  EXPECT_THAT(ErrorOf([] { PolicyConfigFromJson({{"width", 64}, {"heads", 5}}, "cfg.json"); }),
              AllOf(HasSubstr("heads"), HasSubstr("cfg.json")));
  EXPECT_THAT(ErrorOf([] { PolicyConfigFromJson({{"workspace_half", -1.0}}, "c"); }), HasSubstr("workspace_half"));
  EXPECT_THAT(ErrorOf([] { PolicyConfigFromJson(nlohmann::json::array(), "c"); }), HasSubstr("object"));
}

TEST(PolicyConfigTest, HeadIsPointerOrGridAndRoundTrips) {
  EXPECT_EQ(PolicyConfig{}.head, "pointer");
  EXPECT_EQ(PolicyConfigFromJson({{"head", "grid"}}, "c").head, "grid");
  // A file written before heads existed is a pointer policy.
  EXPECT_EQ(PolicyConfigFromJson({{"grid", 32}}, "old.json").head, "pointer");
  EXPECT_THAT(ErrorOf([] { PolicyConfigFromJson({{"head", "blob"}}, "cfg.json"); }),
              AllOf(HasSubstr("head must be pointer, grid or mixture"), HasSubstr("'blob'"), HasSubstr("cfg.json")));
}

// The grid head is the free map alone: no pointer parameters, and its logits are
// query_proj(token 0) . cell keys + cell bias; LogProb is its log-softmax.
TEST(PolicyNetTest, GridHeadHasNoObjectPriorAndLogProbIsItsLogSoftmax) {
  PolicyConfig c;
  c.head = "grid";
  PolicyNet net = MakePolicyNet(c, 3);
  for (const auto& p : net->named_parameters(true)) {
    EXPECT_EQ(p.key().find("pointer"), std::string::npos) << p.key();
    EXPECT_NE(p.key(), "uniform_logit");
  }
  EXPECT_FALSE(net->pointer_log_sigma.defined());
  PolicyConfig pointer;
  EXPECT_LT(ParameterCount(net), ParameterCount(MakePolicyNet(pointer, 3)));
  PickBatch b = MakePickBatch(c, 32, 4);
  b.states[1][13] = 1.0f;  // one row holding green
  torch::NoGradGuard no_grad;
  const torch::Tensor logits = net->forward(b.goals, b.states);
  ASSERT_EQ(logits.sizes(), (std::vector<int64_t>{32, 1024}));
  const torch::Tensor want = torch::addmm(net->cell_bias, net->Encode(b.goals, b.states), net->CellKeys().t());
  EXPECT_TRUE(torch::allclose(logits, want, 1e-6, 1e-5));
  const torch::Tensor lp = net->LogProb(b.goals, b.states, b.cells);
  const torch::Tensor lp_want = torch::log_softmax(logits, 1).gather(1, b.cells.unsqueeze(1)).squeeze(1);
  EXPECT_TRUE(torch::allclose(lp, lp_want, 1e-5, 1e-5));
}

// Why the grid head exists (issue 18): an untrained pointer policy's argmax lands on an object
// (its blobs are the only structure in its logits), which makes stacking far less sparse than the
// task; an untrained grid policy's argmax is an arbitrary cell.
TEST(PolicyNetTest, UntrainedGreedyActionsHitObjectsWithThePointerHeadOnly) {
  auto near_object_share = [](const std::string& head) {
    PolicyConfig c;
    c.head = head;
    const ActionGrid grid{c.grid, c.workspace_half};
    int near = 0, total = 0;
    for (uint64_t seed : {1u, 2u, 3u, 4u}) {
      PolicyNet net = MakePolicyNet(c, seed);
      const PickBatch b = MakePickBatch(c, 100, seed + 50);
      torch::NoGradGuard no_grad;
      const torch::Tensor pick = net->forward(b.goals, b.states).argmax(1);
      for (int64_t i = 0; i < 100; ++i, ++total) {
        bool hit = false;
        for (int obj = 0; obj < 3; ++obj) {
          const int cell = grid.CellOf(b.states[i][3 * obj].item<float>(), b.states[i][3 * obj + 1].item<float>());
          hit = hit || grid.CellDistance(cell, int(pick[i].item<int64_t>())) <= 1;
        }
        near += hit;
      }
    }
    return double(near) / total;
  };
  // 3 objects x 9 cells of 1,024: a uniform pick lands within one cell of an object ~2.6% of the time.
  EXPECT_GT(near_object_share("pointer"), 0.9);
  EXPECT_LT(near_object_share("grid"), 0.15);
  EXPECT_LT(near_object_share("mixture"), 0.15);
}

// The mixture head names no object: no pointer parameters, M Gaussians from the goal token, and
// LogProb is the log-softmax of its logits. Untrained, its widths cover most of the basket, so
// exploration starts near uniform (no cell above a few times 1 / 1,024).
TEST(PolicyNetTest, MixtureHeadHasNoObjectPriorAndStartsBroad) {
  PolicyConfig c;
  c.head = "mixture";
  c.components = 3;
  PolicyNet net = MakePolicyNet(c, 3);
  for (const auto& p : net->named_parameters(true)) {
    EXPECT_EQ(p.key().find("pointer"), std::string::npos) << p.key();
    EXPECT_NE(p.key(), "uniform_logit");
  }
  EXPECT_EQ(net->mixture_proj->weight.size(0), 4 * 3);
  const PickBatch b = MakePickBatch(c, 32, 4);
  torch::NoGradGuard no_grad;
  const torch::Tensor logits = net->forward(b.goals, b.states);
  ASSERT_EQ(logits.sizes(), (std::vector<int64_t>{32, 1024}));
  EXPECT_LT(torch::softmax(logits, 1).max().item<double>(), 10.0 / 1024);
  const torch::Tensor lp = net->LogProb(b.goals, b.states, b.cells);
  const torch::Tensor lp_want = torch::log_softmax(logits, 1).gather(1, b.cells.unsqueeze(1)).squeeze(1);
  EXPECT_TRUE(torch::allclose(lp, lp_want, 1e-5, 1e-5));
  EXPECT_THAT(ErrorOf([] { PolicyConfigFromJson({{"head", "mixture"}, {"components", 0}}, "c.json"); }),
              HasSubstr("components must lie in [1, 16]"));
  EXPECT_THAT(ErrorOf([] { PolicyConfigFromJson({{"type_init", -0.5}}, "c.json"); }),
              AllOf(HasSubstr("type_init must lie in [0, 10]"), HasSubstr("c.json")));
}

TEST(PolicyNetTest, ForwardShapesAndBadInputs) {
  const PolicyConfig c;
  PolicyNet net = MakePolicyNet(c, 1);
  const PickBatch b = MakePickBatch(c, 3, 2);
  const torch::Tensor logits = net->forward(b.goals, b.states);
  EXPECT_EQ(logits.sizes(), (std::vector<int64_t>{3, 1024}));
  EXPECT_TRUE(torch::isfinite(logits).all().item<bool>());
  EXPECT_EQ(net->cell_features.sizes(), (std::vector<int64_t>{1024, 32}));
  EXPECT_THAT(ErrorOf([&] { net->forward(b.goals.narrow(1, 0, 100), b.states); }), HasSubstr("goal must be [B, 128]"));
  EXPECT_THAT(ErrorOf([&] { net->forward(b.goals, b.states.narrow(1, 0, 14)); }), HasSubstr("state must be [B, 15]"));
  EXPECT_THAT(ErrorOf([&] { net->forward(b.goals, b.states.narrow(0, 0, 2)); }), HasSubstr("batch"));
  EXPECT_THAT(ErrorOf([&] { net->forward(b.goals[0], b.states); }), HasSubstr("goal must be"));
}

// A batch whose rows hold red, green, blue or nothing in turn, and a net whose blobs matter (large
// object scores, a wider blob), so LogProb's factorised normaliser is tested where it counts.
TEST(PolicyNetTest, LogProbEqualsLogSoftmaxOfForwardWithAndWithoutTheFreeMap) {
  for (bool free_map : {false, true}) {
    PolicyConfig c;
    c.free_map = free_map;
    PolicyNet net = MakePolicyNet(c, 3);
    {
      torch::NoGradGuard no_grad;
      net->pointer_prior->bias.copy_(torch::tensor({4.0f, -1.0f, 2.5f}));
      net->pointer_log_sigma.fill_(std::log(0.03));
      net->uniform_logit.fill_(-0.7);
    }
    PickBatch b = MakePickBatch(c, 64, 9);
    for (int64_t i = 0; i < 64; ++i) {
      const int64_t held = i % 4;
      if (held < 3) b.states[i][12 + held] = 1.0f;
    }
    b.cells = torch::randint(0, c.grid * c.grid, {64}, torch::kInt64);
    b.cells.narrow(0, 0, 16).copy_(MakePickBatch(c, 16, 9).cells);  // some rows at an object's cell
    torch::NoGradGuard no_grad;
    const torch::Tensor want = torch::log_softmax(net->forward(b.goals, b.states), 1).gather(1, b.cells.unsqueeze(1)).squeeze(1);
    const torch::Tensor got = net->LogProb(b.goals, b.states, b.cells);
    EXPECT_TRUE(torch::allclose(got, want, 1e-5, 1e-4)) << "free_map " << free_map << ": max diff "
                                                        << (got - want).abs().max().item<float>();
    EXPECT_THAT(ErrorOf([&] { net->LogProb(b.goals, b.states, b.cells.narrow(0, 0, 3)); }), HasSubstr("cells must be [64]"));
  }
}

// Carrying an object, its own blob (which would lie under the tool) is masked: a policy that
// strongly prefers red picks red when free, and holding red does not set it down where it hangs.
TEST(PolicyNetTest, HeldObjectsOwnBlobIsMasked) {
  const PolicyConfig c;
  PolicyNet net = MakePolicyNet(c, 5);
  {
    torch::NoGradGuard no_grad;
    net->pointer_prior->bias.copy_(torch::tensor({8.0f, 0.0f, 0.0f}));
  }
  PickBatch b = MakePickBatch(c, 1, 4);
  const ActionGrid grid{c.grid, c.workspace_half};
  torch::NoGradGuard no_grad;
  const auto s = b.states[0];
  EXPECT_EQ(net->forward(b.goals, b.states).argmax(1).item<int64_t>(),
            grid.CellOf(s[0].item<float>(), s[1].item<float>()));
  torch::Tensor holding = b.states.clone();
  holding[0][12] = 1.0f;                                   // red held ...
  holding[0][9] = holding[0][0], holding[0][10] = holding[0][1];  // ... under the tool
  const torch::Tensor logits = net->forward(b.goals, holding);
  const int tool_cell = grid.CellOf(holding[0][9].item<float>(), holding[0][10].item<float>());
  // Red's blob (score 8) adds nothing there: the logit is the uniform map's (0), not ~8.
  EXPECT_NEAR(logits[0][tool_cell].item<float>(), 0.0f, 0.01f);
  EXPECT_NE(logits.argmax(1).item<int64_t>(), tool_cell);
}

TEST(PolicyNetTest, CellFeaturesAreTheFourierFeaturesOfTheCellCentres) {
  PolicyConfig c;
  c.grid = 8;
  PolicyNet net = MakePolicyNet(c, 0);
  const ActionGrid g{c.grid, c.workspace_half};
  const auto xy = g.CenterOf(19);
  const torch::Tensor f =
      FourierFeatures(torch::tensor({float(xy[0]), float(xy[1])}), c.workspace_half, net->fourier_freqs);
  EXPECT_TRUE(torch::allclose(f, net->cell_features[19], 1e-6, 1e-6));
  // Frequencies run from 1 to grid/2 cycles across the workspace.
  EXPECT_NEAR(net->fourier_freqs[0].item<double>(), M_PI, 1e-6);
  EXPECT_NEAR(net->fourier_freqs[c.fourier_bands - 1].item<double>(), M_PI * 4, 1e-5);
}

TEST(PolicyNetTest, InitIsDeterministicInTheSeed) {
  const PolicyConfig c;
  torch::manual_seed(1);
  PolicyNet a = MakePolicyNet(c, 42);
  torch::manual_seed(2);  // the global generator does not matter
  PolicyNet b = MakePolicyNet(c, 42);
  PolicyNet d = MakePolicyNet(c, 43);
  const PickBatch x = MakePickBatch(c, 4, 5);
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::equal(a->forward(x.goals, x.states), b->forward(x.goals, x.states)));
  EXPECT_FALSE(torch::equal(a->forward(x.goals, x.states), d->forward(x.goals, x.states)));
  EXPECT_GT(ParameterCount(a), 50000);
}

TEST(PolicyActorTest, IsADeepFrozenCopy) {
  const PolicyConfig c;
  PolicyNet net = MakePolicyNet(c, 3);
  const PolicyActor actor(net);
  const PickBatch x = MakePickBatch(c, 4, 6);
  torch::NoGradGuard no_grad;
  const torch::Tensor before = actor.Logits(x.goals, x.states);
  EXPECT_TRUE(torch::allclose(before, net->forward(x.goals, x.states), 1e-5, 1e-5));
  for (auto& p : net->parameters()) p.add_(1.0);  // training the original later
  EXPECT_TRUE(torch::equal(actor.Logits(x.goals, x.states), before));
  EXPECT_EQ(actor.config().grid, 32);
}

TEST(PolicyActorTest, GreedyIsArgmaxAndSameSeedSameActions) {
  const PolicyConfig c;
  const PolicyActor actor(MakePolicyNet(c, 4));
  const PickBatch x = MakePickBatch(c, 16, 7);
  const torch::Tensor argmax = actor.Logits(x.goals, x.states).argmax(1);
  std::mt19937_64 rng(1);
  for (int64_t i = 0; i < 16; ++i) {
    EXPECT_EQ(actor.Act(x.goals[i], Row(x.states, i), ActConfig{1.0, 0.5, true}, rng), argmax[i].item<int64_t>());
  }
  std::vector<int> first, second, other;
  std::mt19937_64 r1(99), r2(99), r3(100);
  for (int64_t i = 0; i < 16; ++i) {
    first.push_back(actor.Act(x.goals[i], Row(x.states, i), ActConfig{}, r1));
    second.push_back(actor.Act(x.goals[i], Row(x.states, i), ActConfig{}, r2));
    other.push_back(actor.Act(x.goals[i], Row(x.states, i), ActConfig{}, r3));
  }
  EXPECT_EQ(first, second);
  EXPECT_NE(first, other);
  EXPECT_THAT(ErrorOf([&] { actor.Act(x.goals, Row(x.states, 0), ActConfig{}, r1); }), HasSubstr("goal must be [128]"));
}

TEST(PolicyActorTest, EpsilonOneIsUniformAndTemperatureSamplesTheSoftmax) {
  // Peaked logits: epsilon = 1 must ignore them. Chi-square over 64 cells (63 dof: mean 63,
  // sd 11.2); 140 is ~7 sd out.
  constexpr int kCells = 64, kDraws = 64000;
  std::vector<float> logits(kCells, 0.0f);
  logits[5] = 50.0f;
  std::vector<int> count(kCells, 0);
  std::mt19937_64 rng(3);
  for (int i = 0; i < kDraws; ++i) ++count[SampleCell(logits.data(), kCells, ActConfig{1.0, 1.0, false}, rng)];
  double chi2 = 0.0;
  const double expect = double(kDraws) / kCells;
  for (int n : count) chi2 += (n - expect) * (n - expect) / expect;
  EXPECT_LT(chi2, 140.0);
  // epsilon = 0: softmax of [0, log 3] / T=1 -> 1/4, 3/4; at T = 2 -> 1/(1+sqrt 3).
  const std::vector<float> two = {0.0f, float(std::log(3.0))};
  for (double t : {1.0, 2.0}) {
    int ones = 0;
    for (int i = 0; i < 20000; ++i) ones += SampleCell(two.data(), 2, ActConfig{t, 0.0, false}, rng);
    const double p1 = 1.0 - 1.0 / (1.0 + std::pow(3.0, 1.0 / t));
    EXPECT_NEAR(ones / 20000.0, p1, 0.015) << "T " << t;
  }
  // Greedy picks the peak; epsilon 0 at a low temperature too.
  EXPECT_EQ(SampleCell(logits.data(), kCells, ActConfig{1.0, 0.0, true}, rng), 5);
  EXPECT_EQ(SampleCell(logits.data(), kCells, ActConfig{0.1, 0.0, false}, rng), 5);
  EXPECT_THROW(SampleCell(logits.data(), kCells, ActConfig{0.0, 0.1, false}, rng), Error);
  EXPECT_THROW(SampleCell(logits.data(), kCells, ActConfig{1.0, 1.5, false}, rng), Error);
}

TEST(PolicyActorTest, ConcurrentActsMatchSequentialOnes) {
  const PolicyConfig c;
  const PolicyActor actor(MakePolicyNet(c, 5));
  const PickBatch x = MakePickBatch(c, 40, 8);
  std::vector<std::array<float, kPolicyStateSize>> rows;
  for (int64_t i = 0; i < 40; ++i) rows.push_back(Row(x.states, i));
  const auto run = [&](int thread, std::vector<int>& out) {
    std::mt19937_64 rng(1000 + thread);
    for (int rep = 0; rep < 3; ++rep)
      for (int64_t i = 0; i < 40; ++i) out.push_back(actor.Act(x.goals[i], rows[std::size_t(i)], ActConfig{}, rng));
  };
  std::vector<std::vector<int>> sequential(4), concurrent(4);
  for (int t = 0; t < 4; ++t) run(t, sequential[std::size_t(t)]);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      torch::set_num_threads(1);
      run(t, concurrent[std::size_t(t)]);
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(concurrent, sequential);
}

}  // namespace
}  // namespace lcagent::policy
