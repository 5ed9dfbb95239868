#include "agent/episode.h"

#include <gtest/gtest.h>

#include "agent/subgoal_rewards.h"
#include "core/error.h"

namespace lcagent::agent {
namespace {

Episode MakeEpisode(int actions, int embed_dim) {
  Episode e;
  e.index = 42;
  e.reset_seed = 0xfeedbeefull;
  for (int t = 0; t <= actions; ++t) {
    std::array<float, kStateSize> s{};
    for (int i = 0; i < kStateSize; ++i) s[i] = static_cast<float>(t * 100 + i);
    e.states.push_back(s);
    CaptionTruth truth{};
    truth[t % kNumCaptions] = true;
    e.truth.push_back(truth);
    for (int i = 0; i < embed_dim; ++i) e.embeddings.push_back(static_cast<float>(t) + 0.5f * i);
  }
  for (int t = 0; t < actions; ++t) e.cells.push_back(t * 7);
  e.embed_dim = embed_dim;
  e.reward_step = actions;
  return e;
}

TEST(Episode, SerializationRoundTrips) {
  const std::vector<Episode> in = {MakeEpisode(3, 4), MakeEpisode(10, 0)};
  const auto bytes = SerializeEpisodes(in);
  const auto out = DeserializeEpisodes(bytes.data(), bytes.size());
  ASSERT_EQ(out.size(), 2u);
  for (size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].index, in[i].index);
    EXPECT_EQ(out[i].reset_seed, in[i].reset_seed);
    EXPECT_EQ(out[i].states, in[i].states);
    EXPECT_EQ(out[i].truth, in[i].truth);
    EXPECT_EQ(out[i].cells, in[i].cells);
    EXPECT_EQ(out[i].embeddings, in[i].embeddings);
    EXPECT_EQ(out[i].embed_dim, in[i].embed_dim);
    EXPECT_EQ(out[i].reward_step, in[i].reward_step);
  }
}

TEST(Episode, TruncatedOrCorruptMessagesAreErrors) {
  const auto bytes = SerializeEpisodes({MakeEpisode(3, 4)});
  for (size_t cut : {size_t{0}, size_t{3}, bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_THROW(DeserializeEpisodes(bytes.data(), cut), Error) << cut;
  }
  auto bad = bytes;
  bad[0] ^= 0xff;
  EXPECT_THROW(DeserializeEpisodes(bad.data(), bad.size()), Error);
  auto extra = bytes;
  extra.push_back(0);
  EXPECT_THROW(DeserializeEpisodes(extra.data(), extra.size()), Error);
}

TEST(DetectSubgoals, OracleReadsTheAnnotatorAndEnvHasNoSubgoals) {
  const Episode e = MakeEpisode(3, 0);  // caption t % 9 true at o_t
  SubgoalSet s;
  s.captions = {AllCaptions()[1], AllCaptions()[3]};
  const auto d = DetectSubgoals(e, RewardSource::kOracle, s);
  ASSERT_EQ(d.size(), 4u);
  EXPECT_EQ(d[1], (std::vector<bool>{true, false}));
  EXPECT_EQ(d[3], (std::vector<bool>{false, true}));
  EXPECT_EQ(d[0], (std::vector<bool>{false, false}));
  const auto env = DetectSubgoals(e, RewardSource::kEnv, s);
  ASSERT_EQ(env.size(), 4u);
  EXPECT_TRUE(env[2].empty());
}

TEST(DetectSubgoals, VlmThresholdsTheCosineAtGamma) {
  Episode e = MakeEpisode(2, 2);
  e.embeddings = {1, 0, 0.8f, 0.6f, 0, 1};  // o_0 along x, o_1 between (cosine 0.6 with y), o_2 along y
  SubgoalSet s;
  s.captions = {AllCaptions()[0]};
  s.text = {{0, 1}};
  s.gamma = 0.59;
  auto d = DetectSubgoals(e, RewardSource::kVlm, s);
  EXPECT_EQ(d[0][0], false);
  EXPECT_EQ(d[1][0], true);  // cosine 0.6 > 0.59
  EXPECT_EQ(d[2][0], true);
  s.gamma = 0.61;
  d = DetectSubgoals(e, RewardSource::kVlm, s);
  EXPECT_EQ(d[1][0], false);
  EXPECT_EQ(d[2][0], true);
  const Episode unembedded = MakeEpisode(2, 0);
  EXPECT_THROW(DetectSubgoals(unembedded, RewardSource::kVlm, s), Error);
  EXPECT_THROW(ParseRewardSource("vlms"), Error);
  EXPECT_EQ(ParseRewardSource("oracle"), RewardSource::kOracle);
}

}  // namespace
}  // namespace lcagent::agent
