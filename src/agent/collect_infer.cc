#include "agent/collect_infer.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "agent/infer_rewards.h"
#include "agent/run_files.h"
#include "core/error.h"
#include "core/text_file.h"
#include "io/sha256.h"
#include "store/lifelong_store.h"
#include "core/rng.h"
#include "core/task.h"
#include "planner/planner_registry.h"
#include "vlm/detector.h"

namespace lcagent::agent {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

constexpr uint64_t kTrainStream = 3, kPolicyInitStream = 7, kBcStream = 11;

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }
double Nan() { return std::numeric_limits<double>::quiet_NaN(); }

// Parses a metrics.csv row back (the columns MetricsCsvRow writes).
RoundMetrics ParseRow(const std::string& line, const std::string& source) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
  if (f.size() != 17) throw Error(source + ": a metrics row with " + std::to_string(f.size()) + " columns, expected 17");
  auto d = [](const std::string& s) { return s == "nan" ? Nan() : std::stod(s); };
  RoundMetrics m;
  try {
    m.round = std::stoi(f[0]);
    m.env_steps = std::stoll(f[1]);
    m.episodes = std::stoll(f[2]);
    m.buffer_samples = std::stoll(f[3]);
    m.buffer_prefixes = std::stoll(f[4]);
    m.env_rewards = std::stoll(f[5]);
    m.subgoal_rewards = std::stoll(f[6]);
    m.subgoal_rewards_true = std::stoll(f[7]);
    m.subgoal_missed = std::stoll(f[8]);
    m.reward_precision = d(f[9]);
    m.eval_success = d(f[10]);
    m.bc_loss = d(f[11]);
    m.collect_s = d(f[12]);
    m.infer_s = d(f[13]);
    m.bc_s = d(f[14]);
    m.eval_s = d(f[15]);
    m.wall_s = d(f[16]);
  } catch (const std::exception&) {
    throw Error(source + ": cannot parse the metrics row '" + line + "'");
  }
  return m;
}

}  // namespace

std::string MetricsCsvHeader() {
  return "round,env_steps,episodes,buffer_samples,buffer_prefixes,env_rewards,subgoal_rewards,"
         "subgoal_rewards_true,subgoal_missed,reward_precision,eval_success,bc_loss,collect_s,infer_s,bc_s,"
         "eval_s,wall_s";
}

std::string MetricsCsvRow(const RoundMetrics& m) {
  std::ostringstream s;
  s << m.round << ',' << m.env_steps << ',' << m.episodes << ',' << m.buffer_samples << ',' << m.buffer_prefixes << ','
    << m.env_rewards << ',' << m.subgoal_rewards << ',' << m.subgoal_rewards_true << ',' << m.subgoal_missed << ','
    << CsvNumber(m.reward_precision) << ',' << CsvNumber(m.eval_success) << ',' << CsvNumber(m.bc_loss) << ',' << CsvNumber(m.collect_s)
    << ',' << CsvNumber(m.infer_s) << ',' << CsvNumber(m.bc_s) << ',' << CsvNumber(m.eval_s) << ',' << CsvNumber(m.wall_s);
  return s.str();
}

CollectInferRun::CollectInferRun(AgentConfig config, std::string dir, CollectorFactory factory)
    : config_(std::move(config)), dir_(std::move(dir)), factory_(std::move(factory)) {}

CollectInferRun::~CollectInferRun() = default;

std::unique_ptr<CollectInferRun> CollectInferRun::Create(const AgentConfig& config, const std::string& dir,
                                                         CollectorFactory factory) {
  if (fs::exists(dir) && !(fs::is_directory(dir) && fs::is_empty(dir))) {
    throw Error("run directory " + dir + " already exists; continue it with --resume " + dir +
                " or choose another --out (nothing was overwritten)");
  }
  std::unique_ptr<CollectInferRun> run(new CollectInferRun(config, dir, std::move(factory)));
  run->Init();  // plans, loads the VLM: fails before anything is written
  fs::create_directories(dir);
  WriteFileAtomically(fs::path(dir) / "config.json", AgentConfigToJson(run->config_).dump(2) + "\n");
  const json plan = CaptionTexts(run->subgoals_.captions);
  WriteFileAtomically(fs::path(dir) / "plan.json",
                      json{{"task", config.task}, {"planner", config.planner.backend}, {"subgoals", plan}}.dump(2) + "\n");
  WriteFileAtomically(fs::path(dir) / "metrics.csv", MetricsCsvHeader() + "\n");
  WriteFileAtomically(fs::path(dir) / "run_id", run->run_id_ + "\n");
  return run;
}

std::unique_ptr<CollectInferRun> CollectInferRun::Resume(const std::string& dir, int64_t max_env_steps,
                                                         CollectorFactory factory) {
  return Load(dir, max_env_steps, std::move(factory), false);
}

std::unique_ptr<CollectInferRun> CollectInferRun::Open(const std::string& dir, int horizon) {
  auto run = Load(dir, 0, nullptr, true, horizon);
  if (run->history_.empty()) throw Error(dir + " has no checkpoint yet: nothing to inspect");
  return run;
}

std::unique_ptr<CollectInferRun> CollectInferRun::Load(const std::string& dir, int64_t max_env_steps,
                                                       CollectorFactory factory, bool read_only, int horizon) {
  const fs::path config_path = fs::path(dir) / "config.json";
  if (!fs::exists(config_path)) {
    throw Error(dir + " is not a run directory (no config.json); start a run there with lcagent train --out " + dir);
  }
  AgentConfig config = AgentConfigFromJson(ReadJsonFile(config_path), config_path.string());
  if (max_env_steps > 0) config.max_env_steps = max_env_steps;
  if (horizon > 0) config.env.horizon = horizon;
  std::unique_ptr<CollectInferRun> run(new CollectInferRun(config, dir, std::move(factory)));
  run->read_only_ = read_only;
  const fs::path id_path = fs::path(dir) / "run_id";
  if (fs::exists(id_path)) {
    run->run_id_ = ReadWholeFile(id_path);
    while (!run->run_id_.empty() && std::isspace(static_cast<unsigned char>(run->run_id_.back()))) run->run_id_.pop_back();
  }
  run->Init();
  if (!read_only && !fs::exists(id_path)) WriteFileAtomically(id_path, run->run_id_ + "\n");  // a run from before run ids
  run->LoadCheckpoint();
  return run;
}

void CollectInferRun::Init() {
  if (config_.episodes_per_round < 1) throw Error("episodes per round must be at least 1");
  if (config_.eval_episodes < 1) throw Error("evaluation episodes must be at least 1");
  if (config_.bc_steps < 0) throw Error("BC steps per round must not be negative");
  if (config_.async_bc && config_.learner_threads != 1) {
    throw Error("async_bc needs learner_threads = 1 (the actors share libtorch's thread pool), got " +
                std::to_string(config_.learner_threads));
  }
  if (!(config_.prefix_decay > 0.0 && config_.prefix_decay <= 1.0)) {
    throw Error("prefix_decay must lie in (0, 1], got " + std::to_string(config_.prefix_decay));
  }
  if (!(config_.env_reward_share >= 0.0 && config_.env_reward_share < 1.0)) {
    throw Error("env_reward_share must lie in [0, 1), got " + std::to_string(config_.env_reward_share));
  }
  const Task task = ParseTask(config_.task);
  auto planner = MakePlanner(config_.planner);
  const PlanResult plan = planner->Plan(config_.task);
  if (plan.subgoals.empty()) throw Error("the planner gave no sub-goals for '" + config_.task + "'");
  const std::string vlm_dir = ResolvedVlmDir(config_);
  try {
    detector_ = std::make_shared<const vlm::Detector>(vlm::Detector::Load(vlm_dir));
  } catch (const Error& e) {
    throw Error("cannot load the VLM from " + vlm_dir + ": " + e.what() +
                " (pass --vlm DIR with a model directory written by lcagent vlm-train)");
  }
  subgoals_.captions = plan.subgoals;
  subgoals_.gamma = detector_->gamma();
  const torch::Tensor text = detector_->Embed(CaptionTexts(plan.subgoals)).contiguous();
  const int d = static_cast<int>(text.size(1));
  if (d != config_.policy.goal_dim) {
    throw Error("the VLM at " + vlm_dir + " embeds into " + std::to_string(d) + " dimensions, the policy expects " +
                std::to_string(config_.policy.goal_dim) + " (policy.goal_dim)");
  }
  // The goal: the normalised mean of the sub-goal embeddings (distinct per plan; the word-level
  // VLM tokenizer knows caption words only, so the instruction itself cannot be embedded).
  goal_.assign(d, 0.f);
  for (int g = 0; g < text.size(0); ++g) {
    const float* row = text.data_ptr<float>() + g * d;
    subgoals_.text.emplace_back(row, row + d);
    for (int i = 0; i < d; ++i) goal_[i] += row[i];
  }
  double norm = 0;
  for (float v : goal_) norm += v * v;
  for (float& v : goal_) v = static_cast<float>(v / std::sqrt(norm));

  StackEnvConfig env = config_.env;
  prototype_ = std::make_unique<StackEnv>(env, task);
  config_.policy.workspace_half = config_.env.workspace_half;
  policy::PolicyNet net = policy::MakePolicyNet(config_.policy, DeriveSeed(config_.seed, kPolicyInitStream));
  trainer_ = std::make_unique<policy::BcTrainer>(net, config_.bc);
  buffer_ = std::make_unique<TaskBuffer>(d);
  goal_id_ = buffer_->AddGoal(goal_);
  const policy::ActionGrid grid{config_.policy.grid, config_.env.workspace_half};
  if (run_id_.empty()) {
    run_id_ = NewRunId(dir_);
  }
  if (!config_.store.empty() && !read_only_) {
    store_ = std::make_unique<store::LifelongStore>(store::LifelongStore::OpenForAppend(
        config_.store, StoreMetaFor(config_.env, RenderConfig{}, prototype_->PhysicsStateSize(), config_.store_images)));
    vlm_sha256_ = Sha256File((fs::path(vlm_dir) / "model.safetensors").string());
  }
  if (factory_) {
    collector_ = factory_(prototype_->model(), config_, detector_);
  } else {
    collector_ = std::make_unique<ThreadCollector>(prototype_->model(), config_.env, grid, config_.actors,
                                                   NeedsImages(config_.rewards) ? detector_ : nullptr);
  }
}

RoundMetrics CollectInferRun::Evaluate(RoundMetrics m) {
  const auto t0 = Clock::now();
  CollectRequest req;
  req.task = prototype_->task();
  req.goal = goal_;
  req.act.greedy = true;
  req.stream_seed = config_.eval_seed;
  req.first_episode = 0;
  req.episodes = config_.eval_episodes;
  const policy::PolicyActor actor(trainer_->net());
  const auto episodes = collector_->Collect(actor, req);
  int solved = 0;
  for (const auto& e : episodes) solved += e.solved();
  m.eval_success = static_cast<double>(solved) / episodes.size();
  m.eval_s = Seconds(t0);
  return m;
}

std::vector<Episode> CollectInferRun::Rollouts(const policy::ActConfig& act, uint64_t stream_seed, int episodes) {
  CollectRequest req;
  req.task = prototype_->task();
  req.goal = goal_;
  req.act = act;
  req.stream_seed = stream_seed;
  req.episodes = episodes;
  const policy::PolicyActor actor(trainer_->net());
  return collector_->Collect(actor, req);
}

void CollectInferRun::AddPrefixes(const std::vector<Episode>& episodes, const InferOutcome& outcome) {
  for (const PrefixToAdd& p : outcome.prefixes) {
    buffer_->AddPrefix(episodes[p.episode], p.length, goal_id_, config_.prefix_decay, p.source);
  }
}

void CollectInferRun::ExtractAndTransfer(RoundMetrics& m) {
  if (!store_ || !config_.reuse || store_->Shards().empty()) return;
  // Its own env: the predicate and re-rendering move the weld flags of the model they use, and
  // the actors copy the prototype's model.
  StackEnv env(prototype_->model(), config_.env, prototype_->task());
  ExtractionContext ctx;
  ctx.detector = detector_.get();
  ctx.vlm_sha256 = vlm_sha256_;
  ctx.env = &env;
  ctx.grid = policy::ActionGrid{config_.policy.grid, config_.env.workspace_half};
  ctx.write_cache = true;
  extraction_ = ExtractFromStore(*store_, prototype_->task(), subgoals_, {config_.rewards, config_.plan_order}, ctx,
                                 [this](const std::vector<Episode>& episodes, const InferOutcome& outcome) {
                                   AddPrefixes(episodes, outcome);
                                 });
  const auto t0 = Clock::now();
  m.bc_loss = RunBc(0, config_.reuse_bc_steps);
  m.bc_s = Seconds(t0);
  m.buffer_samples = buffer_->size();
  m.buffer_prefixes = buffer_->prefixes();
  nlohmann::json j = extraction_.ToJson();
  j["store"] = config_.store;
  j["bc_steps"] = config_.reuse_bc_steps;
  j["bc_loss"] = m.bc_loss;
  j["buffer_samples"] = m.buffer_samples;
  WriteFileAtomically(fs::path(dir_) / "extraction.json", j.dump(2) + "\n");
}

void CollectInferRun::AppendToStore(const std::vector<Episode>& episodes, int round) {
  if (!store_) return;
  const policy::ActionGrid grid{config_.policy.grid, config_.env.workspace_half};
  std::vector<store::StoredEpisode> stored;
  stored.reserve(episodes.size());
  for (const Episode& e : episodes) stored.push_back(ToStoredEpisode(e, config_.task, run_id_, grid));
  std::ostringstream key;
  key << run_id_ << "_r" << std::setw(6) << std::setfill('0') << round;
  store_->Append(stored, key.str(), NeedsImages(config_.rewards) ? vlm_sha256_ : "");
}

double CollectInferRun::RunBc(int round, int steps) {
  if (steps < 0) steps = config_.bc_steps;
  if (!BcHasWork(buffer_->size(), steps)) return Nan();
  // Actor threads set libtorch's (process-wide) intra-op pool to 1; an asynchronous learner must not
  // resize it under them (AgentConfig validation keeps learner_threads at 1 then).
  if (!config_.async_bc) torch::set_num_threads(std::max(1, config_.learner_threads));
  std::mt19937_64 rng(DeriveSeed(DeriveSeed(config_.seed, kBcStream), round));
  double loss = 0;
  for (int s = 0; s < steps; ++s) {
    const BcBatch b = buffer_->Sample(config_.bc.batch_size, rng, config_.balance_rewards, config_.env_reward_share);
    loss += trainer_->Step(b.goals, b.states, b.cells);
  }
  return loss / steps;
}

RoundMetrics CollectInferRun::Step() {
  if (read_only_) throw Error("the run " + dir_ + " was opened read-only (for inspection); resume it to train");
  const auto start = Clock::now();
  RoundMetrics m = totals_;
  m.collect_s = m.infer_s = m.bc_s = m.busy_s = 0;
  m.bc_loss = Nan();
  if (history_.empty()) {
    m.round = 0;  // the untrained policy, or the one trained on what the store held
    ExtractAndTransfer(m);
  } else {
    m.round = history_.back().round + 1;
    // Collect.
    auto t0 = Clock::now();
    CollectRequest req;
    req.task = prototype_->task();
    req.goal = goal_;
    req.act = config_.act;
    req.stream_seed = DeriveSeed(config_.seed, kTrainStream);
    req.first_episode = m.episodes;
    req.episodes = config_.episodes_per_round;
    req.embed = NeedsImages(config_.rewards);
    req.record_physics = store_ != nullptr;
    req.record_images = store_ != nullptr && config_.store_images;
    std::vector<Episode> episodes;
    double overlapped_s = 0;
    {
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
            m.bc_loss = RunBc(m.round);
            m.bc_s = Seconds(b0);
          } catch (...) {
            learner_error = std::current_exception();
          }
        });
      }
      try {
        episodes = collector_->Collect(actor, req);
      } catch (...) {
        if (learner.joinable()) learner.join();
        throw;
      }
      m.collect_s = Seconds(t0);
      if (learner.joinable()) learner.join();
      if (learner_error) std::rethrow_exception(learner_error);
      overlapped_s = Seconds(t0);
    }
    m.collect = collector_->last_stats();
    // Infer: rewards -> prefixes -> task buffer.
    t0 = Clock::now();
    const InferOutcome inferred = InferRewards(episodes, subgoals_, {config_.rewards, config_.plan_order});
    m.env_steps += inferred.env_steps;
    m.episodes += inferred.episodes;
    m.env_rewards += inferred.env_rewards;
    m.subgoal_rewards += inferred.subgoal_rewards;
    m.subgoal_rewards_true += inferred.subgoal_rewards_true;
    m.subgoal_missed += inferred.subgoal_missed;
    for (const auto& [caption, n] : inferred.rewards_per_subgoal) per_subgoal_[caption] += n;
    AddPrefixes(episodes, inferred);
    m.reward_precision = m.subgoal_rewards ? static_cast<double>(m.subgoal_rewards_true) / m.subgoal_rewards : Nan();
    m.buffer_samples = buffer_->size();
    m.buffer_prefixes = buffer_->prefixes();
    AppendToStore(episodes, m.round);
    m.infer_s = Seconds(t0);
    if (!config_.async_bc) {
      t0 = Clock::now();
      m.bc_loss = RunBc(m.round);
      m.bc_s = Seconds(t0);
    }
    m.busy_s = (config_.async_bc ? overlapped_s : m.collect_s + m.bc_s) + m.infer_s;
    m.steps_per_s = m.busy_s > 0 ? (m.env_steps - totals_.env_steps) / m.busy_s : 0;
  }
  m = Evaluate(m);
  const double round_s = Seconds(start);
  session_s_ += round_s;
  m.wall_s = totals_.wall_s + round_s;
  totals_ = m;
  history_.push_back(m);
  Persist(m);
  return m;
}

bool CollectInferRun::Finished() const {
  if (history_.empty()) return false;
  const RoundMetrics& last = history_.back();
  if (config_.target_success > 0 && last.eval_success >= config_.target_success) return true;
  return last.env_steps >= config_.max_env_steps;
}

void CollectInferRun::Persist(const RoundMetrics& m) {
  const fs::path dir(dir_);
  AppendLine((dir / "metrics.csv").string(), MetricsCsvRow(m));
  CommitCheckpoint(dir_, m.round, [&](const std::string& tmp_dir) {
    const fs::path tmp(tmp_dir);
    trainer_->Save((tmp / "trainer.safetensors").string());
    buffer_->Save((tmp / "buffer.safetensors").string());
    json per = json::object();
    for (const auto& [k, v] : per_subgoal_) per[k] = v;
    const json state = {{"round", m.round}, {"env_steps", m.env_steps}, {"episodes", m.episodes},
                        {"env_rewards", m.env_rewards}, {"subgoal_rewards", m.subgoal_rewards},
                        {"subgoal_rewards_true", m.subgoal_rewards_true}, {"subgoal_missed", m.subgoal_missed},
                        {"wall_s", m.wall_s}, {"bc_steps_total", trainer_->steps()},
                        {"rewards_per_subgoal", per},
                        {"rng", "all streams derive from config.seed, the episode counter and the round"}};
    WriteFileAtomically((tmp / "state.json").string(), state.dump(2) + "\n");
  });
  const fs::path policy_tmp = dir / "policy.safetensors.tmp";
  policy::SavePolicy(policy_tmp.string(), trainer_->net());
  fs::rename(policy_tmp, dir / "policy.safetensors");
}

void CollectInferRun::LoadCheckpoint() {
  const fs::path dir(dir_);
  const fs::path metrics = dir / "metrics.csv";
  const std::string latest = LatestCheckpoint(dir_);
  if (latest.empty()) {
    // Killed before the first checkpoint: nothing to keep but the config; start over.
    if (!read_only_) WriteFileAtomically(metrics, MetricsCsvHeader() + "\n");
    return;
  }
  const fs::path ckpt(latest);
  const json state = ReadJsonFile(ckpt / "state.json");
  trainer_->Load((ckpt / "trainer.safetensors").string());
  *buffer_ = TaskBuffer::Load((ckpt / "buffer.safetensors").string());
  goal_id_ = buffer_->AddGoal(goal_);
  const int round = state.at("round").get<int>();
  for (const auto& [k, v] : state.at("rewards_per_subgoal").items()) per_subgoal_[k] = v.get<int64_t>();
  // Keep the metrics rows up to the checkpoint's round; later ones belong to a lost round.
  std::stringstream lines(fs::exists(metrics) ? ReadWholeFile(metrics) : "");
  std::string line, kept = MetricsCsvHeader() + "\n";
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    RoundMetrics m;
    try {
      m = ParseRow(line, metrics.string());
    } catch (const Error&) {
      break;  // a row cut short by the kill
    }
    if (m.round > round) break;
    history_.push_back(m);
    kept += line + "\n";
  }
  if (history_.empty() || history_.back().round != round) {
    throw Error(metrics.string() + " lacks the row of round " + std::to_string(round) +
                " that the checkpoint " + ckpt.string() + " holds; the run directory is corrupt");
  }
  if (!read_only_) WriteFileAtomically(metrics, kept);
  totals_ = history_.back();
}

}  // namespace lcagent::agent
