// The MPI collector's wire formats (no MPI needed); the multi-rank run itself is tested end to end
// under mpirun in tests/cli/mpi_train_test.cc.
#include "agent/mpi_collector.h"
#include "agent/mpi_messages.h"

#include <cmath>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/error.h"
#include "policy/policy_actor.h"

namespace lcagent::agent {
namespace {

CollectRequest SampleRequest() {
  CollectRequest q;
  q.task = SequenceTask({{Color::kRed, Color::kBlue}, {Color::kGreen, Color::kRed}});
  q.goal = {0.25f, -1.5f, 3.0f, 1e-7f};
  q.act.temperature = 0.7;
  q.act.epsilon = 0.05;
  q.act.greedy = true;
  q.stream_seed = 0xfedcba9876543210ull;
  q.first_episode = 1234567890123ll;
  q.episodes = 77;
  q.embed = true;
  return q;
}

TEST(MpiCollector, RequestRoundTrips) {
  for (const CollectRequest& in : {SampleRequest(), CollectRequest{}}) {
    const auto bytes = SerializeCollectRequest(in);
    const CollectRequest out = DeserializeCollectRequest(bytes.data(), bytes.size());
    EXPECT_TRUE(out.task == in.task);
    EXPECT_EQ(out.goal, in.goal);
    EXPECT_EQ(out.act.temperature, in.act.temperature);
    EXPECT_EQ(out.act.epsilon, in.act.epsilon);
    EXPECT_EQ(out.act.greedy, in.act.greedy);
    EXPECT_EQ(out.stream_seed, in.stream_seed);
    EXPECT_EQ(out.first_episode, in.first_episode);
    EXPECT_EQ(out.episodes, in.episodes);
    EXPECT_EQ(out.embed, in.embed);
  }
  CollectRequest grasp;
  grasp.task = GraspTask(Color::kGreen);
  const auto bytes = SerializeCollectRequest(grasp);
  EXPECT_TRUE(DeserializeCollectRequest(bytes.data(), bytes.size()).task == grasp.task);
}

TEST(MpiCollector, TruncatedOrCorruptRequestIsAnError) {
  const auto bytes = SerializeCollectRequest(SampleRequest());
  for (size_t n : {size_t{0}, size_t{3}, bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_THROW(DeserializeCollectRequest(bytes.data(), n), Error) << n;
  }
  auto longer = bytes;
  longer.push_back(0);
  EXPECT_THROW(DeserializeCollectRequest(longer.data(), longer.size()), Error);
  auto bad = bytes;
  bad[0] ^= 0xff;  // magic
  EXPECT_THROW(DeserializeCollectRequest(bad.data(), bad.size()), Error);
  bad = bytes;
  bad[4] = 99;  // task kind
  EXPECT_THROW(DeserializeCollectRequest(bad.data(), bad.size()), Error);
}

// Values no sender writes are refused, not passed on to the actors or the metrics.
TEST(MpiCollector, ARequestOrStatsWithValuesNoSenderWritesIsAnError) {
  const auto refused = [](const CollectRequest& q) {
    const auto bytes = SerializeCollectRequest(q);
    EXPECT_THROW(DeserializeCollectRequest(bytes.data(), bytes.size()), Error);
  };
  CollectRequest q = SampleRequest();
  q.episodes = -1;
  refused(q);
  q = SampleRequest();
  q.first_episode = -5;
  refused(q);
  for (double t : {0.0, -1.0, std::nan(""), HUGE_VAL}) {
    q = SampleRequest();
    q.act.temperature = t;
    refused(q);
  }
  for (double e : {-0.1, 1.5, std::nan("")}) {
    q = SampleRequest();
    q.act.epsilon = e;
    refused(q);
  }
  q = SampleRequest();
  q.goal[2] = std::nanf("");
  refused(q);
  for (int k = 0; k < 2; ++k) {
    CollectStats s;
    (k == 0 ? s.env_steps : s.frames_embedded) = -1;
    const auto bytes = SerializeCollectStats(s);
    EXPECT_THROW(DeserializeCollectStats(bytes.data(), bytes.size()), Error);
  }
  CollectStats s;
  s.render_s = std::nan("");
  const auto bytes = SerializeCollectStats(s);
  EXPECT_THROW(DeserializeCollectStats(bytes.data(), bytes.size()), Error);
}

TEST(MpiCollector, StatsRoundTrip) {
  CollectStats s;
  s.env_steps = 123456;
  s.wall_s = 1.5;
  s.env_s = 2.25;
  s.policy_s = 3.125;
  s.render_s = 0.5;
  s.embed_s = 7;
  s.frames_embedded = 4321;
  const auto bytes = SerializeCollectStats(s);
  const CollectStats t = DeserializeCollectStats(bytes.data(), bytes.size());
  EXPECT_EQ(t.env_steps, s.env_steps);
  EXPECT_EQ(t.wall_s, s.wall_s);
  EXPECT_EQ(t.env_s, s.env_s);
  EXPECT_EQ(t.policy_s, s.policy_s);
  EXPECT_EQ(t.render_s, s.render_s);
  EXPECT_EQ(t.embed_s, s.embed_s);
  EXPECT_EQ(t.frames_embedded, s.frames_embedded);
  EXPECT_THROW(DeserializeCollectStats(bytes.data(), bytes.size() - 1), Error);
}

TEST(MpiCollector, WeightsRoundTripBitExactly) {
  torch::set_num_threads(1);
  policy::PolicyConfig config;
  config.width = 32;
  config.grid = 8;
  config.workspace_half = 0.15;
  const policy::PolicyNet net = policy::MakePolicyNet(config, 99);
  const policy::PolicyActor actor(net);
  const auto bytes = SerializePolicyWeights(actor);
  const auto copy = PolicyActorFromWeights(bytes.data(), bytes.size());
  EXPECT_EQ(copy->config().grid, 8);
  EXPECT_EQ(copy->config().width, 32);
  EXPECT_EQ(copy->config().workspace_half, 0.15);
  EXPECT_EQ(SerializePolicyWeights(*copy), bytes);  // every tensor, bit for bit
  const torch::Tensor goals = torch::randn({5, config.goal_dim});
  const torch::Tensor states = torch::randn({5, policy::kPolicyStateSize});
  EXPECT_TRUE(torch::equal(actor.Logits(goals, states), copy->Logits(goals, states)));
  // Sampled actions agree too (same rng stream, same logits).
  std::mt19937_64 a(7), b(7);
  std::array<float, policy::kPolicyStateSize> s{};
  const torch::Tensor goal = goals[0].contiguous();
  for (int i = 0; i < 20; ++i) {
    s[i % s.size()] = 0.01f * i;
    EXPECT_EQ(actor.Act(goal, s, {}, a), copy->Act(goal, s, {}, b));
  }
}

TEST(MpiCollector, CorruptWeightsAreAnError) {
  policy::PolicyConfig config;
  config.width = 32;
  config.grid = 8;
  const policy::PolicyActor actor(policy::MakePolicyNet(config, 1));
  auto bytes = SerializePolicyWeights(actor);
  EXPECT_THROW(PolicyActorFromWeights(bytes.data(), bytes.size() / 2), Error);
  EXPECT_THROW(PolicyActorFromWeights(bytes.data(), 0), Error);
}

TEST(MpiCollector, SessionIsANoOpWithoutMpirun) {
  if (MpiSession::LaunchedByMpirun()) GTEST_SKIP() << "this test binary runs under mpirun";
  const MpiSession mpi;
  EXPECT_FALSE(mpi.active());
  EXPECT_EQ(mpi.rank(), 0);
  EXPECT_EQ(mpi.size(), 1);
  EXPECT_THROW(ServeActorRank(), Error);  // MPI was never initialised
}

}  // namespace
}  // namespace lcagent::agent
