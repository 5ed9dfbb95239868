#include "agent/round_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <iomanip>
#include <limits>
#include <random>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "agent/checkpoint_state.h"
#include "core/error.h"
#include "core/files.h"
#include "core/rng.h"
#include "io/sha256.h"
#include "policy/policy_actor.h"
#include "policy/scene_symmetry.h"
#include "store/lifelong_store.h"
#include "vlm/detector.h"

namespace lcagent::agent {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

constexpr uint64_t kTrainStream = 3, kPolicyInitStream = 7, kBcStream = 11, kDrawStream = 13;

double Nan() { return std::numeric_limits<double>::quiet_NaN(); }

}  // namespace

void CheckLoopConfig(const AgentConfig& c) {
  if (c.episodes_per_round < 1) throw Error("episodes per round must be at least 1");
  if (c.eval_episodes < 1) throw Error("evaluation episodes must be at least 1");
  if (c.eval_every < 1) throw Error("the evaluation interval (eval_every) must be at least 1 round, got " + std::to_string(c.eval_every));
  if (c.bc_steps < 0) throw Error("BC steps per round must not be negative");
  if (c.bc_shift < 0 || c.bc_shift > c.policy.grid / 4) {
    throw Error("bc_shift must lie in [0, " + std::to_string(c.policy.grid / 4) + "] cells (a quarter of the grid), got " +
                std::to_string(c.bc_shift));
  }
  if (c.async_bc && c.learner_threads != 1) {
    throw Error("async_bc needs learner_threads = 1 (the actors share libtorch's thread pool), got " +
                std::to_string(c.learner_threads));
  }
  if (!(c.prefix_decay > 0.0 && c.prefix_decay <= 1.0)) {
    throw Error("prefix_decay must lie in (0, 1], got " + std::to_string(c.prefix_decay));
  }
  if (!(c.env_reward_share >= 0.0 && c.env_reward_share < 1.0)) {
    throw Error("env_reward_share must lie in [0, 1), got " + std::to_string(c.env_reward_share));
  }
}

std::shared_ptr<const vlm::Detector> LoadRunDetector(const AgentConfig& config) {
  const std::string vlm_dir = ResolvedVlmDir(config);
  try {
    return std::make_shared<const vlm::Detector>(vlm::Detector::Load(vlm_dir));
  } catch (const Error& e) {
    throw Error("cannot load the VLM from " + vlm_dir + ": " + e.what() +
                " (pass --vlm DIR with a model directory written by lcagent vlm-train)");
  }
}

std::vector<std::vector<float>> EmbedCaptions(const vlm::Detector& detector, const std::vector<Caption>& captions,
                                              int goal_dim, const std::string& vlm_dir) {
  const torch::Tensor text = detector.Embed(CaptionTexts(captions)).contiguous();
  const int d = static_cast<int>(text.size(1));
  if (d != goal_dim) {
    throw Error("the VLM at " + vlm_dir + " embeds into " + std::to_string(d) + " dimensions, the policy expects " +
                std::to_string(goal_dim) + " (policy.goal_dim)");
  }
  std::vector<std::vector<float>> rows;
  for (int g = 0; g < text.size(0); ++g) {
    const float* row = text.data_ptr<float>() + g * d;
    rows.emplace_back(row, row + d);
  }
  return rows;
}

RoundLoop::RoundLoop(AgentConfig config, GoalSet goals, std::shared_ptr<const vlm::Detector> detector, RunDirectory dir,
                     std::string run_id, CollectorFactory factory, bool read_only)
    : config_(std::move(config)),
      goals_(std::move(goals)),
      detector_(std::move(detector)),
      dir_(std::move(dir)),
      run_id_(std::move(run_id)),
      factory_(std::move(factory)),
      read_only_(read_only) {
  if (goals_.goals.empty()) throw Error("a run needs at least one goal");
  if (!(goals_.reset_growth > 1.0)) {
    throw Error("reset_growth must exceed 1, got " + std::to_string(goals_.reset_growth));
  }
  if (goals_.reset_samples > 0 && config_.async_bc) {
    throw Error("a run that re-initialises its policy cannot use async_bc (BC runs after each round)");
  }
  for (const RunGoal& g : goals_.goals) {
    if (!g.slug.empty()) columns_.goal_slugs.push_back(g.slug);
  }
  if (!columns_.goal_slugs.empty() && columns_.goal_slugs.size() != goals_.goals.size()) {
    throw Error("either every goal of a run has a slug or none has");
  }
  if (columns_.goal_slugs.empty() && goals_.goals.size() != 1) throw Error("a run of several goals needs their slugs");
  prototype_ = std::make_unique<StackEnv>(config_.env, goals_.goals[0].task);
  config_.policy.workspace_half = config_.env.workspace_half;
  policy::PolicyNet net = policy::MakePolicyNet(config_.policy, DeriveSeed(config_.seed, kPolicyInitStream));
  trainer_ = std::make_unique<policy::BcTrainer>(net, config_.bc);
  const int d = config_.policy.goal_dim;
  buffer_ = std::make_unique<TaskBuffer>(d);
  for (const RunGoal& g : goals_.goals) goal_ids_.push_back(buffer_->AddGoal(g.embedding));
  goal_episodes_.assign(goals_.goals.size(), 0);
  next_reset_ = goals_.reset_samples;
  if (!config_.store.empty() && !read_only_) {
    store_ = std::make_unique<store::LifelongStore>(store::LifelongStore::OpenForAppend(
        config_.store, StoreMetaFor(config_.env, RenderConfig{}, prototype_->PhysicsStateSize(), config_.store_images)));
    vlm_sha256_ = Sha256File(ResolvedVlmDir(config_) + "/model.safetensors");
  }
  if (factory_) {
    collector_ = factory_(prototype_->model(), config_, detector_);
  } else {
    collector_ = std::make_unique<ThreadCollector>(prototype_->model(), config_.env, Grid(), config_.actors,
                                                   NeedsImages(config_.rewards) ? detector_ : nullptr);
  }
}

RoundLoop::~RoundLoop() = default;

void RoundLoop::Evaluate(RoundMetrics& m) {
  const auto t0 = Clock::now();
  const policy::PolicyActor actor(trainer_->net());
  m.success.clear();
  for (const RunGoal& goal : goals_.goals) {
    CollectRequest req;
    req.task = goal.task;
    req.goal = goal.embedding;
    req.act.greedy = true;
    req.stream_seed = config_.eval_seed;  // the same starts for every goal
    req.first_episode = 0;
    req.episodes = config_.eval_episodes;
    int solved = 0;
    for (const Episode& e : collector_->Collect(actor, req)) solved += e.solved();
    m.success.push_back(static_cast<double>(solved) / req.episodes);
  }
  m.eval_success = 0;
  m.min_success = 1;
  for (double v : m.success) {
    m.eval_success += v / m.success.size();
    m.min_success = std::min(m.min_success, v);
  }
  m.eval_s = SecondsSince(t0);
}

std::unique_ptr<policy::PolicyActor> RoundLoop::Snapshot() const {
  return std::make_unique<policy::PolicyActor>(trainer_->net());
}

std::vector<Episode> RoundLoop::Rollouts(int goal, const policy::ActConfig& act, uint64_t stream_seed, int episodes) {
  CollectRequest req;
  req.task = goals_.goals.at(goal).task;
  req.goal = goals_.goals.at(goal).embedding;
  req.act = act;
  req.stream_seed = stream_seed;
  req.episodes = episodes;
  const policy::PolicyActor actor(trainer_->net());
  return collector_->Collect(actor, req);
}

void RoundLoop::AddPrefixes(const std::vector<Episode>& episodes, const InferOutcome& outcome, int own_goal) {
  if (!goals_.captions_are_goals) {
    for (const PrefixToAdd& p : outcome.prefixes) {
      buffer_->AddPrefix(episodes[p.episode], p.length, goal_ids_[own_goal], config_.prefix_decay, p.source);
    }
    return;
  }
  std::set<std::tuple<size_t, int, int>> added;  // (episode, goal, length): the env reward and the
                                                  // detection of the same caption give one prefix
  for (const PrefixToAdd& p : outcome.prefixes) {
    const int goal = p.source == 0 ? own_goal : p.source - 1;
    if (goal < 0) continue;
    if (!added.insert({p.episode, goal, p.length}).second) continue;
    buffer_->AddPrefix(episodes[p.episode], p.length, goal_ids_[goal], config_.prefix_decay, 1 + goal);
  }
}

void RoundLoop::ExtractAndTransfer(RoundMetrics& m) {
  if (!store_ || !config_.reuse || store_->Shards().empty()) return;
  // Its own env: the predicate and re-rendering move the weld flags of the model they use, and
  // the actors copy the prototype's model.
  StackEnv env(prototype_->model(), config_.env, prototype_->task());
  ExtractionContext ctx;
  ctx.detector = detector_.get();
  ctx.vlm_sha256 = vlm_sha256_;
  ctx.env = &env;
  ctx.grid = Grid();
  ctx.write_cache = true;
  const int own_goal = goals_.captions_are_goals ? -1 : 0;
  extraction_ = ExtractFromStore(*store_, prototype_->task(), goals_.detect, goals_.infer, ctx,
                                 [this, own_goal](const std::vector<Episode>& episodes, const InferOutcome& outcome) {
                                   AddPrefixes(episodes, outcome, own_goal);
                                 });
  const auto t0 = Clock::now();
  m.bc_loss = RunBc(0, config_.reuse_bc_steps);
  m.bc_s = SecondsSince(t0);
  m.buffer_samples = buffer_->size();
  m.buffer_prefixes = buffer_->prefixes();
  json j = extraction_.ToJson();
  j["store"] = config_.store;
  j["bc_steps"] = config_.reuse_bc_steps;
  j["bc_loss"] = m.bc_loss;
  j["buffer_samples"] = m.buffer_samples;
  dir_.WriteJson(run_file::kExtraction, j);
}

void RoundLoop::AppendToStore(const std::vector<Episode>& episodes, int round, int goal) {
  if (!store_) return;
  const RunGoal& g = goals_.goals[goal];
  const policy::ActionGrid grid = Grid();
  std::vector<store::StoredEpisode> stored;
  stored.reserve(episodes.size());
  for (const Episode& e : episodes) stored.push_back(ToStoredEpisode(e, g.store_task, run_id_, grid));
  std::ostringstream key;
  key << run_id_ << "_r" << std::setw(6) << std::setfill('0') << round;
  if (!g.slug.empty()) key << "_" << g.slug;
  store_->Append(stored, key.str(), NeedsImages(config_.rewards) ? vlm_sha256_ : "");
}

double RoundLoop::RunBc(int round, int steps) {
  if (!BcHasWork(buffer_->size(), steps)) return Nan();
  // Actor threads set libtorch's (process-wide) intra-op pool to 1; an asynchronous learner must not
  // resize it under them (CheckLoopConfig keeps learner_threads at 1 then).
  if (!config_.async_bc) torch::set_num_threads(std::max(1, config_.learner_threads));
  std::mt19937_64 rng(DeriveSeed(DeriveSeed(config_.seed, kBcStream), round));
  const policy::SceneAugment augment{config_.bc_symmetry, config_.bc_shift};
  const policy::ActionGrid grid = Grid();
  double loss = 0;
  for (int s = 0; s < steps; ++s) {
    BcBatch b = buffer_->Sample(config_.bc.batch_size, rng, config_.balance_rewards, goals_.env_reward_share);
    policy::AugmentBatch(b.states, b.cells, grid, augment, rng);
    loss += trainer_->Step(b.goals, b.states, b.cells);
  }
  return loss / steps;
}

double RoundLoop::TrainRound(int round) {
  if (goals_.reset_samples > 0 && buffer_->size() >= next_reset_) {
    // A fresh policy, trained on the whole buffer (see SkillsConfig::reset_samples).
    ++resets_;
    trainer_ = std::make_unique<policy::BcTrainer>(
        policy::MakePolicyNet(config_.policy, DeriveSeed(DeriveSeed(config_.seed, kPolicyInitStream), resets_)),
        config_.bc);
    const double loss = RunBc(round, goals_.reset_bc_steps);
    while (next_reset_ <= buffer_->size()) next_reset_ = static_cast<int64_t>(std::ceil(next_reset_ * goals_.reset_growth));
    return loss;
  }
  return RunBc(round, config_.bc_steps);
}

RoundMetrics RoundLoop::Step() {
  if (read_only_) throw Error("the run " + dir_.dir() + " was opened read-only (for inspection); resume it to train");
  const auto start = Clock::now();
  RoundMetrics m = totals_;
  m.collect_s = m.infer_s = m.bc_s = m.busy_s = m.store_s = 0;
  m.checkpoint_s = checkpoint_s_;
  m.bc_loss = Nan();
  m.collect = CollectStats{};
  if (history_.empty()) {
    m.round = 0;  // the untrained policy, or the one trained on what the store held
    ExtractAndTransfer(m);
  } else {
    m.round = history_.back().round + 1;
    const size_t n_goals = goals_.goals.size();
    // Episodes per goal: one goal takes them all; several are drawn with weight 1.1 - their last
    // greedy success (the first round: uniformly).
    std::vector<int> count(n_goals, 0);
    if (n_goals == 1) {
      count[0] = config_.episodes_per_round;
    } else {
      std::mt19937_64 draw(DeriveSeed(DeriveSeed(config_.seed, kDrawStream), static_cast<uint64_t>(m.round)));
      std::vector<double> weight;
      for (double s : LastEvaluated().success) weight.push_back(1.1 - s);
      std::discrete_distribution<size_t> pick(weight.begin(), weight.end());
      for (int k = 0; k < config_.episodes_per_round; ++k) ++count[pick(draw)];
    }
    // Collect.
    const uint64_t train_stream = DeriveSeed(config_.seed, kTrainStream);
    std::vector<std::vector<Episode>> episodes(n_goals);
    double overlapped_s = 0;
    {
      const auto t0 = Clock::now();
      const policy::PolicyActor actor(trainer_->net());
      // Asynchronous BC: the learner trains on the buffer as it stood before this round while the
      // actors collect with the snapshot above (so the actors lag one round behind the learner, as
      // in the paper's Collect & Infer). Collection stays on this thread: MPI calls come from it.
      std::thread learner;
      std::exception_ptr learner_error;
      if (config_.async_bc) {
        learner = std::thread([this, &m, &learner_error] {
          try {
            const auto b0 = Clock::now();
            m.bc_loss = RunBc(m.round, config_.bc_steps);
            m.bc_s = SecondsSince(b0);
          } catch (...) {
            learner_error = std::current_exception();
          }
        });
      }
      try {
        for (size_t g = 0; g < n_goals; ++g) {
          if (count[g] == 0) continue;
          const auto c0 = Clock::now();
          CollectRequest req;
          req.task = goals_.goals[g].task;
          req.goal = goals_.goals[g].embedding;
          req.act = config_.act;
          req.stream_seed = goals_.per_goal_streams ? DeriveSeed(train_stream, g) : train_stream;
          req.first_episode = goal_episodes_[g];
          req.episodes = count[g];
          req.embed = NeedsImages(config_.rewards);
          req.record_physics = store_ != nullptr;
          req.record_images = store_ != nullptr && config_.store_images;
          episodes[g] = collector_->Collect(actor, req);
          m.collect_s += SecondsSince(c0);
          m.collect += collector_->last_stats();
          goal_episodes_[g] += count[g];
        }
      } catch (...) {
        if (learner.joinable()) learner.join();
        throw;
      }
      if (learner.joinable()) learner.join();
      if (learner_error) std::rethrow_exception(learner_error);
      overlapped_s = SecondsSince(t0);
    }
    // Infer: rewards -> prefixes -> task buffer, goal by goal; then the store.
    for (size_t g = 0; g < n_goals; ++g) {
      if (count[g] == 0) continue;
      const auto t0 = Clock::now();
      const InferOutcome inferred = InferRewards(episodes[g], goals_.detect, goals_.infer);
      m.env_steps += inferred.env_steps;
      m.episodes += inferred.episodes;
      m.env_rewards += inferred.env_rewards;
      m.subgoal_rewards += inferred.subgoal_rewards;
      m.subgoal_rewards_true += inferred.subgoal_rewards_true;
      m.subgoal_missed += inferred.subgoal_missed;
      for (const auto& [caption, n] : inferred.rewards_per_subgoal) per_subgoal_[caption] += n;
      AddPrefixes(episodes[g], inferred, static_cast<int>(g));
      const auto s0 = Clock::now();
      AppendToStore(episodes[g], m.round, static_cast<int>(g));
      m.store_s += SecondsSince(s0);
      m.infer_s += SecondsSince(t0);
    }
    m.reward_precision = m.subgoal_rewards ? static_cast<double>(m.subgoal_rewards_true) / m.subgoal_rewards : Nan();
    m.buffer_samples = buffer_->size();
    m.buffer_prefixes = buffer_->prefixes();
    if (!config_.async_bc) {
      const auto t0 = Clock::now();
      m.bc_loss = TrainRound(m.round);
      m.bc_s = SecondsSince(t0);
    }
    m.busy_s = (config_.async_bc ? overlapped_s : m.collect_s + m.bc_s) + m.infer_s;
    m.steps_per_s = m.busy_s > 0 ? (m.env_steps - totals_.env_steps) / m.busy_s : 0;
  }
  // Round 0, every eval_every-th round and the last (its steps reach the budget) are evaluated.
  if (m.round % config_.eval_every == 0 || m.env_steps >= config_.max_env_steps) {
    Evaluate(m);
  } else {
    m.success.assign(goals_.goals.size(), Nan());
    m.eval_success = m.min_success = Nan();
    m.eval_s = 0;
  }
  // The previous round's checkpoint was written after its row: it counts here.
  const double round_s = SecondsSince(start) + (std::isnan(checkpoint_s_) ? 0.0 : checkpoint_s_);
  session_s_ += round_s;
  m.wall_s = totals_.wall_s + round_s;
  totals_ = m;
  history_.push_back(m);
  const auto p0 = Clock::now();
  Persist(m);
  checkpoint_s_ = SecondsSince(p0);
  return m;
}

const RoundMetrics& RoundLoop::LastEvaluated() const {
  for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
    if (!std::isnan(it->eval_success)) return *it;
  }
  throw Error("no evaluated round yet");  // round 0 always is
}

bool RoundLoop::Finished() const {
  if (history_.empty()) return false;
  const RoundMetrics& last = history_.back();
  if (config_.target_success > 0 && last.min_success >= config_.target_success) return true;
  return last.env_steps >= config_.max_env_steps;
}

void RoundLoop::Persist(const RoundMetrics& m) {
  dir_.AppendMetricsRow(MetricsCsvRow(m, columns_));
  dir_.CommitCheckpoint(m.round, [&](const std::string& tmp_dir) {
    trainer_->Save(tmp_dir + "/" + run_file::kTrainer);
    buffer_->Save(tmp_dir + "/" + run_file::kBuffer);
    json per = json::object();
    for (const auto& [k, v] : per_subgoal_) per[k] = v;
    const json state = {{"round", m.round}, {"env_steps", m.env_steps}, {"episodes", m.episodes},
                        {"goal_episodes", goal_episodes_}, {"next_reset", next_reset_}, {"resets", resets_},
                        {"env_rewards", m.env_rewards}, {"subgoal_rewards", m.subgoal_rewards},
                        {"subgoal_rewards_true", m.subgoal_rewards_true}, {"subgoal_missed", m.subgoal_missed},
                        {"wall_s", m.wall_s}, {"bc_steps_total", trainer_->steps()},
                        {"rewards_per_subgoal", per},
                        {"rng", "all streams derive from config.seed, the per-goal episode counters and the round"}};
    WriteFileAtomically(tmp_dir + "/" + run_file::kState, state.dump(2) + "\n");
  });
  dir_.Publish(run_file::kPolicy, [&](const std::string& tmp) { policy::SavePolicy(tmp, trainer_->net()); });
}

void RoundLoop::Restore() {
  const std::string header = MetricsCsvHeader(columns_);
  const std::string latest = dir_.LatestCheckpoint();
  if (latest.empty()) {
    // Killed before the first checkpoint: nothing to keep but the config; start over.
    if (!read_only_) dir_.StartMetrics(header);
    return;
  }
  const std::string state_path = latest + "/" + run_file::kState;
  const json state = ReadJsonFile(state_path);
  trainer_->Load(latest + "/" + run_file::kTrainer);
  *buffer_ = TaskBuffer::Load(latest + "/" + run_file::kBuffer);
  goal_ids_.clear();
  for (const RunGoal& g : goals_.goals) goal_ids_.push_back(buffer_->AddGoal(g.embedding));
  const CheckpointCounters counters =
      ParseCheckpointState(state, CheckpointExpectation{goals_.goals.size(), goals_.reset_samples}, state_path);
  const int round = counters.round;
  goal_episodes_ = counters.goal_episodes;
  next_reset_ = counters.next_reset;
  resets_ = counters.resets;
  for (const auto& [k, n] : counters.rewards_per_subgoal) per_subgoal_[k] = n;
  const std::string source = dir_.path(run_file::kMetrics);
  // A run written before the newer timing columns reads under its own header; resuming it
  // rewrites metrics.csv under the whole one (NaN in the columns it lacked).
  RunDirectory::MetricsUpgrade upgrade;
  upgrade.accepts = [&](const std::string& old) { return MetricsHeaderReadable(old, columns_); };
  upgrade.rewrite = [&](const std::string& old, const std::string& row) {
    return MetricsCsvRow(ParseMetricsRow(old, row, columns_, source), columns_);
  };
  std::vector<RoundMetrics> parsed;  // every row read; the first `kept` of them are the run's
  const size_t kept = dir_.MetricsUpTo(
                              round, header,
                              [&](const std::string& file_header, const std::string& line) {
                                parsed.push_back(ParseMetricsRow(file_header, line, columns_, source));
                                return parsed.back().round;
                              },
                              read_only_, upgrade)
                          .size();
  history_.assign(parsed.begin(), parsed.begin() + kept);
  totals_ = history_.back();
  checkpoint_s_ = Nan();  // written by the session before: not timed here
}

}  // namespace lcagent::agent
