#include "agent/skill_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "agent/infer_rewards.h"
#include "agent/run_files.h"
#include "core/error.h"
#include "core/rng.h"
#include "core/text.h"
#include "io/sha256.h"
#include "store/lifelong_store.h"
#include "vlm/detector.h"

namespace lcagent::agent {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

constexpr uint64_t kTrainStream = 3, kPolicyInitStream = 7, kBcStream = 11, kDrawStream = 13;

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }
double Nan() { return std::numeric_limits<double>::quiet_NaN(); }

}  // namespace

SkillRun::SkillRun(SkillsConfig config, std::string dir, CollectorFactory factory)
    : config_(std::move(config)), dir_(std::move(dir)), factory_(std::move(factory)) {}

SkillRun::~SkillRun() = default;

std::unique_ptr<SkillRun> SkillRun::Create(const SkillsConfig& config, const std::string& dir, CollectorFactory factory) {
  if (fs::exists(dir) && !(fs::is_directory(dir) && fs::is_empty(dir))) {
    throw Error("skills directory " + dir + " already exists; continue it with --resume " + dir +
                " or choose another --out (nothing was overwritten)");
  }
  std::unique_ptr<SkillRun> run(new SkillRun(config, dir, std::move(factory)));
  run->Init();  // loads the VLM, checks the skills: fails before anything is written
  fs::create_directories(dir);
  WriteFileAtomically(fs::path(dir) / "config.json", SkillsConfigToJson(run->config_).dump(2) + "\n");
  json skills = json::array();
  for (const Caption& c : run->skills_) skills.push_back({{"caption", CaptionText(c)}, {"slug", SkillSlug(c)}});
  const std::string vlm_dir = ResolvedVlmDir(run->config_.agent);
  WriteFileAtomically(fs::path(dir) / "skills.json",
                      json{{"skills", skills}, {"vlm_dir", vlm_dir},
                           {"vlm_sha256", Sha256File((fs::path(vlm_dir) / "model.safetensors").string())}}
                              .dump(2) + "\n");
  WriteFileAtomically(fs::path(dir) / "metrics.csv", run->CsvHeader() + "\n");
  WriteFileAtomically(fs::path(dir) / "run_id", run->run_id_ + "\n");
  return run;
}

std::unique_ptr<SkillRun> SkillRun::Resume(const std::string& dir, int64_t max_env_steps, CollectorFactory factory) {
  const fs::path config_path = fs::path(dir) / "config.json";
  if (!fs::exists(config_path)) {
    throw Error(dir + " is not a skills directory (no config.json); start one with lcagent train-skills --out " + dir);
  }
  SkillsConfig config = SkillsConfigFromJson(ReadJsonFile(config_path), config_path.string());
  if (max_env_steps > 0) config.agent.max_env_steps = max_env_steps;
  std::unique_ptr<SkillRun> run(new SkillRun(config, dir, std::move(factory)));
  const fs::path id_path = fs::path(dir) / "run_id";
  if (fs::exists(id_path)) run->run_id_ = Trim(ReadWholeFile(id_path));
  run->Init();
  run->LoadCheckpoint();
  return run;
}

void SkillRun::Init() {
  const AgentConfig& a = config_.agent;
  if (a.episodes_per_round < 1) throw Error("episodes per round must be at least 1");
  if (a.eval_episodes < 1) throw Error("evaluation episodes must be at least 1");
  if (a.bc_steps < 0) throw Error("BC steps per round must not be negative");
  if (a.async_bc) throw Error("skill runs do not support async_bc (BC runs after each round)");
  if (!(a.prefix_decay > 0.0 && a.prefix_decay <= 1.0)) {
    throw Error("prefix_decay must lie in (0, 1], got " + std::to_string(a.prefix_decay));
  }
  skills_ = ParseSkillList(config_.skills);
  const std::string vlm_dir = ResolvedVlmDir(a);
  try {
    detector_ = std::make_shared<const vlm::Detector>(vlm::Detector::Load(vlm_dir));
  } catch (const Error& e) {
    throw Error("cannot load the VLM from " + vlm_dir + ": " + e.what() +
                " (pass --vlm DIR with a model directory written by lcagent vlm-train)");
  }
  captions_.captions = skills_;
  captions_.gamma = detector_->gamma();
  const torch::Tensor text = detector_->Embed(CaptionTexts(skills_)).contiguous();
  const int d = static_cast<int>(text.size(1));
  if (d != a.policy.goal_dim) {
    throw Error("the VLM at " + vlm_dir + " embeds into " + std::to_string(d) + " dimensions, the policy expects " +
                std::to_string(a.policy.goal_dim) + " (policy.goal_dim)");
  }
  for (int g = 0; g < text.size(0); ++g) {
    const float* row = text.data_ptr<float>() + g * d;
    captions_.text.emplace_back(row, row + d);
  }
  goals_ = SkillGoals(*detector_, skills_);
  mean_caption_cosine_ = MeanCaptionCosine(*detector_);
  config_.agent.policy.workspace_half = a.env.workspace_half;
  prototype_ = std::make_unique<StackEnv>(a.env, SkillTask(skills_[0]));
  policy::PolicyNet net = policy::MakePolicyNet(config_.agent.policy, DeriveSeed(a.seed, kPolicyInitStream));
  trainer_ = std::make_unique<policy::BcTrainer>(net, a.bc);
  buffer_ = std::make_unique<TaskBuffer>(d);
  for (const auto& row : goals_) goal_ids_.push_back(buffer_->AddGoal(row));
  skill_episodes_.assign(skills_.size(), 0);
  if (config_.reset_growth <= 1.0) throw Error("reset_growth must exceed 1, got " + std::to_string(config_.reset_growth));
  next_reset_ = config_.reset_samples;
  if (run_id_.empty()) {
    run_id_ = NewRunId(dir_);
  }
  if (!a.store.empty()) {
    store_ = std::make_unique<store::LifelongStore>(store::LifelongStore::OpenForAppend(
        a.store, StoreMetaFor(a.env, RenderConfig{}, prototype_->PhysicsStateSize(), a.store_images)));
    vlm_sha256_ = Sha256File((fs::path(vlm_dir) / "model.safetensors").string());
  }
  const policy::ActionGrid grid{a.policy.grid, a.env.workspace_half};
  if (factory_) {
    collector_ = factory_(prototype_->model(), config_.agent, detector_);
  } else {
    collector_ = std::make_unique<ThreadCollector>(prototype_->model(), a.env, grid, a.actors,
                                                   NeedsImages(a.rewards) ? detector_ : nullptr);
  }
}

std::string SkillRun::CsvHeader() const {
  std::string h = "round,env_steps,episodes,buffer_samples,buffer_prefixes,env_rewards,subgoal_rewards,"
                  "subgoal_rewards_true,reward_precision,mean_success,min_success";
  for (const Caption& c : skills_) h += ",success_" + SkillSlug(c);
  return h + ",bc_loss,collect_s,infer_s,bc_s,eval_s,wall_s";
}

std::string SkillRun::CsvRow(const SkillRoundMetrics& m) const {
  std::ostringstream s;
  s << m.round << ',' << m.env_steps << ',' << m.episodes << ',' << m.buffer_samples << ',' << m.buffer_prefixes << ','
    << m.env_rewards << ',' << m.subgoal_rewards << ',' << m.subgoal_rewards_true << ',' << CsvNumber(m.reward_precision)
    << ',' << CsvNumber(m.mean_success) << ',' << CsvNumber(m.min_success);
  for (double v : m.success) s << ',' << CsvNumber(v);
  s << ',' << CsvNumber(m.bc_loss) << ',' << CsvNumber(m.collect_s) << ',' << CsvNumber(m.infer_s) << ',' << CsvNumber(m.bc_s) << ','
    << CsvNumber(m.eval_s) << ',' << CsvNumber(m.wall_s);
  return s.str();
}

SkillRoundMetrics SkillRun::ParseRow(const std::string& line, const std::string& source) const {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
  const size_t n = skills_.size();
  if (f.size() != 17 + n) {
    throw Error(source + ": a metrics row with " + std::to_string(f.size()) + " columns, expected " +
                std::to_string(17 + n));
  }
  auto d = [](const std::string& s) { return s == "nan" ? Nan() : std::stod(s); };
  SkillRoundMetrics m;
  try {
    m.round = std::stoi(f[0]);
    m.env_steps = std::stoll(f[1]);
    m.episodes = std::stoll(f[2]);
    m.buffer_samples = std::stoll(f[3]);
    m.buffer_prefixes = std::stoll(f[4]);
    m.env_rewards = std::stoll(f[5]);
    m.subgoal_rewards = std::stoll(f[6]);
    m.subgoal_rewards_true = std::stoll(f[7]);
    m.reward_precision = d(f[8]);
    m.mean_success = d(f[9]);
    m.min_success = d(f[10]);
    for (size_t g = 0; g < n; ++g) m.success.push_back(d(f[11 + g]));
    m.bc_loss = d(f[11 + n]);
    m.collect_s = d(f[12 + n]);
    m.infer_s = d(f[13 + n]);
    m.bc_s = d(f[14 + n]);
    m.eval_s = d(f[15 + n]);
    m.wall_s = d(f[16 + n]);
  } catch (const std::exception&) {
    throw Error(source + ": cannot parse the metrics row '" + line + "'");
  }
  return m;
}

void SkillRun::AddPrefixes(const std::vector<Episode>& episodes, const InferOutcome& outcome, int own_skill) {
  std::set<std::tuple<size_t, int, int>> added;  // (episode, skill, length): the env reward and the
                                                  // detection of the same caption give one prefix
  for (const PrefixToAdd& p : outcome.prefixes) {
    const int skill = p.source == 0 ? own_skill : p.source - 1;
    if (skill < 0) continue;
    if (!added.insert({p.episode, skill, p.length}).second) continue;
    buffer_->AddPrefix(episodes[p.episode], p.length, goal_ids_[skill], config_.agent.prefix_decay, 1 + skill);
  }
}

double SkillRun::RunBc(int round, int steps) {
  if (!BcHasWork(buffer_->size(), steps)) return Nan();
  torch::set_num_threads(std::max(1, config_.agent.learner_threads));
  std::mt19937_64 rng(DeriveSeed(DeriveSeed(config_.agent.seed, kBcStream), round));
  double loss = 0;
  for (int s = 0; s < steps; ++s) {
    const BcBatch b = buffer_->Sample(config_.agent.bc.batch_size, rng, config_.agent.balance_rewards, 0.0);
    loss += trainer_->Step(b.goals, b.states, b.cells);
  }
  return loss / steps;
}

void SkillRun::ExtractAndTransfer(SkillRoundMetrics& m) {
  if (!store_ || !config_.agent.reuse || store_->Shards().empty()) return;
  StackEnv env(prototype_->model(), config_.agent.env, prototype_->task());
  ExtractionContext ctx;
  ctx.detector = detector_.get();
  ctx.vlm_sha256 = vlm_sha256_;
  ctx.env = &env;
  ctx.grid = policy::ActionGrid{config_.agent.policy.grid, config_.agent.env.workspace_half};
  ctx.write_cache = true;
  // The env reward of a stored episode belongs to another task: only the caption detections count.
  extraction_ = ExtractFromStore(*store_, prototype_->task(), captions_, {config_.agent.rewards, false, true}, ctx,
                                 [this](const std::vector<Episode>& episodes, const InferOutcome& outcome) {
                                   AddPrefixes(episodes, outcome, -1);
                                 });
  const auto t0 = Clock::now();
  m.bc_loss = RunBc(0, config_.agent.reuse_bc_steps);
  m.bc_s = Seconds(t0);
  m.buffer_samples = buffer_->size();
  m.buffer_prefixes = buffer_->prefixes();
  json j = extraction_.ToJson();
  j["store"] = config_.agent.store;
  j["bc_steps"] = config_.agent.reuse_bc_steps;
  j["buffer_samples"] = m.buffer_samples;
  WriteFileAtomically(fs::path(dir_) / "extraction.json", j.dump(2) + "\n");
}

void SkillRun::Evaluate(SkillRoundMetrics& m) {
  const auto t0 = Clock::now();
  const policy::PolicyActor actor(trainer_->net());
  m.success.clear();
  for (size_t g = 0; g < skills_.size(); ++g) {
    CollectRequest req;
    req.task = SkillTask(skills_[g]);
    req.goal = goals_[g];
    req.act.greedy = true;
    req.stream_seed = config_.agent.eval_seed;  // the same starts for every skill
    req.episodes = config_.agent.eval_episodes;
    int solved = 0;
    for (const Episode& e : collector_->Collect(actor, req)) solved += e.solved();
    m.success.push_back(static_cast<double>(solved) / req.episodes);
  }
  m.mean_success = 0;
  m.min_success = 1;
  for (double v : m.success) {
    m.mean_success += v / m.success.size();
    m.min_success = std::min(m.min_success, v);
  }
  m.eval_s = Seconds(t0);
}

SkillRoundMetrics SkillRun::Step() {
  const auto start = Clock::now();
  const AgentConfig& a = config_.agent;
  SkillRoundMetrics m = totals_;
  m.collect_s = m.infer_s = m.bc_s = 0;
  m.bc_loss = Nan();
  if (history_.empty()) {
    m.round = 0;
    ExtractAndTransfer(m);
  } else {
    m.round = history_.back().round + 1;
    // Each episode's skill is drawn with probability proportional to 1.1 minus the skill's last
    // greedy success, so the weak skills get the episodes (the first round: uniformly); skill g's
    // episodes are the next ones of its own stream.
    std::mt19937_64 draw(DeriveSeed(DeriveSeed(a.seed, kDrawStream), static_cast<uint64_t>(m.round)));
    std::vector<double> weight;
    for (double s : history_.back().success) weight.push_back(1.1 - s);
    std::discrete_distribution<size_t> pick(weight.begin(), weight.end());
    std::vector<int> count(skills_.size(), 0);
    for (int k = 0; k < a.episodes_per_round; ++k) ++count[pick(draw)];
    const policy::PolicyActor actor(trainer_->net());
    for (size_t g = 0; g < skills_.size(); ++g) {
      if (count[g] == 0) continue;
      auto t0 = Clock::now();
      CollectRequest req;
      req.task = SkillTask(skills_[g]);
      req.goal = goals_[g];
      req.act = a.act;
      req.stream_seed = DeriveSeed(DeriveSeed(a.seed, kTrainStream), g);
      req.first_episode = skill_episodes_[g];
      req.episodes = count[g];
      req.embed = NeedsImages(a.rewards);
      req.record_physics = store_ != nullptr;
      req.record_images = store_ != nullptr && a.store_images;
      const std::vector<Episode> episodes = collector_->Collect(actor, req);
      m.collect_s += Seconds(t0);
      skill_episodes_[g] += count[g];
      t0 = Clock::now();
      const InferOutcome inferred = InferRewards(episodes, captions_, {a.rewards, false, true});
      m.env_steps += inferred.env_steps;
      m.episodes += inferred.episodes;
      m.env_rewards += inferred.env_rewards;
      m.subgoal_rewards += inferred.subgoal_rewards;
      m.subgoal_rewards_true += inferred.subgoal_rewards_true;
      AddPrefixes(episodes, inferred, static_cast<int>(g));
      if (store_) {
        const policy::ActionGrid grid{a.policy.grid, a.env.workspace_half};
        std::vector<store::StoredEpisode> stored;
        for (const Episode& e : episodes) stored.push_back(ToStoredEpisode(e, TaskText(req.task), run_id_, grid));
        std::ostringstream key;
        key << run_id_ << "_r" << std::setw(6) << std::setfill('0') << m.round << "_" << SkillSlug(skills_[g]);
        store_->Append(stored, key.str(), NeedsImages(a.rewards) ? vlm_sha256_ : "");
      }
      m.infer_s += Seconds(t0);
    }
    m.reward_precision = m.subgoal_rewards ? static_cast<double>(m.subgoal_rewards_true) / m.subgoal_rewards : Nan();
    m.buffer_samples = buffer_->size();
    m.buffer_prefixes = buffer_->prefixes();
    const auto t0 = Clock::now();
    if (config_.reset_samples > 0 && buffer_->size() >= next_reset_) {
      // A fresh policy, trained on the whole buffer (see SkillsConfig::reset_samples).
      ++resets_;
      trainer_ = std::make_unique<policy::BcTrainer>(
          policy::MakePolicyNet(config_.agent.policy, DeriveSeed(DeriveSeed(a.seed, kPolicyInitStream), resets_)), a.bc);
      m.bc_loss = RunBc(m.round, config_.reset_bc_steps);
      while (next_reset_ <= buffer_->size()) next_reset_ = static_cast<int64_t>(std::ceil(next_reset_ * config_.reset_growth));
    } else {
      m.bc_loss = RunBc(m.round, a.bc_steps);
    }
    m.bc_s = Seconds(t0);
    const double busy = m.collect_s + m.infer_s + m.bc_s;
    m.steps_per_s = busy > 0 ? (m.env_steps - totals_.env_steps) / busy : 0;
  }
  Evaluate(m);
  const double round_s = Seconds(start);
  session_s_ += round_s;
  m.wall_s = totals_.wall_s + round_s;
  totals_ = m;
  history_.push_back(m);
  Persist(m);
  return m;
}

bool SkillRun::Finished() const {
  if (history_.empty()) return false;
  const SkillRoundMetrics& last = history_.back();
  if (config_.agent.target_success > 0 && last.min_success >= config_.agent.target_success) return true;
  return last.env_steps >= config_.agent.max_env_steps;
}

void SkillRun::Persist(const SkillRoundMetrics& m) {
  AppendLine((fs::path(dir_) / "metrics.csv").string(), CsvRow(m));
  CommitCheckpoint(dir_, m.round, [&](const std::string& tmp_dir) {
    const fs::path tmp(tmp_dir);
    trainer_->Save((tmp / "trainer.safetensors").string());
    buffer_->Save((tmp / "buffer.safetensors").string());
    const json state = {{"round", m.round}, {"env_steps", m.env_steps}, {"episodes", m.episodes},
                        {"skill_episodes", skill_episodes_}, {"next_reset", next_reset_}, {"resets", resets_},
                        {"env_rewards", m.env_rewards},
                        {"subgoal_rewards", m.subgoal_rewards}, {"subgoal_rewards_true", m.subgoal_rewards_true},
                        {"wall_s", m.wall_s}, {"bc_steps_total", trainer_->steps()},
                        {"rng", "all streams derive from config.agent.seed, the per-skill episode counters and the round"}};
    WriteFileAtomically((tmp / "state.json").string(), state.dump(2) + "\n");
  });
  const fs::path policy_tmp = fs::path(dir_) / "policy.safetensors.tmp";
  policy::SavePolicy(policy_tmp.string(), trainer_->net());
  fs::rename(policy_tmp, fs::path(dir_) / "policy.safetensors");
}

void SkillRun::LoadCheckpoint() {
  const std::string metrics = (fs::path(dir_) / "metrics.csv").string();
  const std::string latest = LatestCheckpoint(dir_);
  if (latest.empty()) {
    WriteFileAtomically(metrics, CsvHeader() + "\n");
    return;
  }
  const fs::path ckpt(latest);
  const json state = ReadJsonFile(ckpt / "state.json");
  trainer_->Load((ckpt / "trainer.safetensors").string());
  *buffer_ = TaskBuffer::Load((ckpt / "buffer.safetensors").string());
  goal_ids_.clear();
  for (const auto& row : goals_) goal_ids_.push_back(buffer_->AddGoal(row));
  const int round = state.at("round").get<int>();
  const auto counts = state.at("skill_episodes").get<std::vector<int64_t>>();
  if (counts.size() != skills_.size()) {
    throw Error((ckpt / "state.json").string() + " counts episodes of " + std::to_string(counts.size()) +
                " skills, the config lists " + std::to_string(skills_.size()) + "; the directory is corrupt");
  }
  skill_episodes_ = counts;
  next_reset_ = state.at("next_reset").get<int64_t>();
  resets_ = state.at("resets").get<int>();
  std::stringstream lines(fs::exists(metrics) ? ReadWholeFile(metrics) : "");
  std::string line, kept = CsvHeader() + "\n";
  std::getline(lines, line);
  if (line != CsvHeader()) throw Error(metrics + " has another header than these skills'; the directory is corrupt");
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    SkillRoundMetrics m;
    try {
      m = ParseRow(line, metrics);
    } catch (const Error&) {
      break;  // a row cut short by the kill
    }
    if (m.round > round) break;
    history_.push_back(m);
    kept += line + "\n";
  }
  if (history_.empty() || history_.back().round != round) {
    throw Error(metrics + " lacks the row of round " + std::to_string(round) + " that the checkpoint " +
                ckpt.string() + " holds; the directory is corrupt");
  }
  WriteFileAtomically(metrics, kept);
  totals_ = history_.back();
}

}  // namespace lcagent::agent
