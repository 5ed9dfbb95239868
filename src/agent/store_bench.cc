#include "agent/store_bench.h"

#include <chrono>
#include <filesystem>
#include <memory>

#include <fmt/format.h>
#include <torch/torch.h>

#include "agent/agent_config.h"
#include "agent/collector.h"
#include "agent/extraction.h"
#include "agent/subgoal_rewards.h"
#include "core/error.h"
#include "core/files.h"
#include "core/rng.h"
#include "core/task.h"
#include "io/sha256.h"
#include "policy/policy_actor.h"
#include "store/lifelong_store.h"
#include "vlm/detector.h"

namespace lcagent::agent {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kTask = "Stack all three objects";

struct Bench {
  const StoreBenchConfig& config;
  const std::function<void(const std::string&)>& progress;
  std::shared_ptr<const vlm::Detector> detector;
  std::string sha;
  StackEnv prototype{StackEnvConfig{}, ParseTask(kTask)};
  policy::ActionGrid grid{32, 0.17};

  store::StoreMeta Meta(bool images) const {
    return StoreMetaFor(prototype.config(), RenderConfig{}, prototype.PhysicsStateSize(), images);
  }

  // Fills the store at `dir` with uniform-random episodes until it holds `observations`; returns
  // the raw (uncompressed) bytes per step of what it stored.
  void Fill(const std::string& dir, int64_t observations, bool images) {
    store::LifelongStore st = store::LifelongStore::OpenForAppend(dir, Meta(images));
    int64_t have = 0;
    for (const auto& s : st.Shards()) have += s.observations;
    if (have >= observations) return;
    ThreadCollector collector(prototype.model(), prototype.config(), grid, config.actors, detector);
    const policy::PolicyNet net = policy::MakePolicyNet(policy::PolicyConfig{}, 1);
    const policy::PolicyActor actor(net);
    CollectRequest req;
    req.task = ParseTask(kTask);
    req.goal.assign(std::size_t(net->config.goal_dim), 0.f);
    req.goal[0] = 1.f;
    req.act.epsilon = 1.0;  // uniform random actions: the policy is not consulted
    req.stream_seed = DeriveSeed(config.seed, images ? 2 : 1);
    req.episodes = 200;
    req.embed = true;
    req.record_physics = true;
    req.record_images = images;
    int64_t shard = int64_t(st.Shards().size());
    while (have < observations) {
      req.first_episode = shard * req.episodes;
      const std::vector<Episode> episodes = collector.Collect(actor, req);
      std::vector<store::StoredEpisode> stored;
      for (const Episode& e : episodes) {
        stored.push_back(ToStoredEpisode(e, kTask, "bench", grid));
        have += int64_t(e.states.size());
      }
      st.Append(stored, fmt::format("bench_{:06d}", shard++), sha);
      progress(fmt::format("{}: {} of {} observations", dir, have, observations));
    }
  }

  // Extraction of `kTask`'s sub-goals (VLM rewards) over the store at `dir` with the VLM hash `use_sha`.
  ExtractionStats Extract(const std::string& dir, const std::string& use_sha) {
    store::LifelongStore st = store::LifelongStore::OpenReadOnly(dir);
    SubgoalSet subgoals;
    subgoals.gamma = detector->gamma();
    for (const char* text : {"The robot is grasping the red object", "The red object is on top of the blue object",
                             "The robot is grasping the green object", "The green object is on top of the red object"}) {
      const torch::Tensor t = detector->Embed(std::vector<std::string>{text}).contiguous();
      subgoals.text.emplace_back(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
    }
    subgoals.captions.resize(subgoals.text.size());  // only the embeddings are scored here
    StackEnv env(prototype.model(), prototype.config(), ParseTask(kTask));
    ExtractionContext ctx;
    ctx.detector = detector.get();
    ctx.vlm_sha256 = use_sha;
    ctx.env = &env;
    ctx.grid = grid;
    return ExtractFromStore(st, ParseTask(kTask), subgoals, {RewardSource::kVlm, false}, ctx,
                            [](const std::vector<Episode>&, const InferOutcome&) {});
  }

  // Reads every shard's cached embeddings and scores them against 4 sub-goal texts: the cache path
  // alone (I/O included), without the env predicate or the relabeling.
  nlohmann::json ScoreCache(const std::string& dir) {
    store::LifelongStore st = store::LifelongStore::OpenReadOnly(dir);
    const torch::Tensor text = detector->Embed(std::vector<std::string>{
        "The robot is grasping the red object", "The red object is on top of the blue object",
        "The robot is grasping the green object", "The green object is on top of the red object"}).contiguous();
    const auto t0 = Clock::now();
    int64_t rows = 0, detected = 0;
    for (const auto& shard : st.Shards()) {
      const auto emb = st.Embeddings(shard, sha);
      if (!emb) throw Error("bench store: shard " + shard.path + " has no cache of this VLM");
      const torch::Tensor e = torch::from_blob(const_cast<float*>(emb->rows.data()),
                                               {int64_t(emb->rows.size()) / emb->dim, emb->dim}, torch::kFloat32);
      detected += vlm::Detector::Scores(e, text).gt(detector->gamma()).sum().item<int64_t>();
      rows += e.size(0);
    }
    const double s = SecondsSince(t0);
    return {{"observations", rows}, {"seconds", s}, {"observations_per_s", rows / s}, {"detections", detected}};
  }
};

// Bytes on disk per stored step (an action and its observations), against the same arrays
// uncompressed: per step actions (2 float), rewards (float), dones (int64), the physics state
// (P doubles), obs and next_obs (state: 15 floats, captions: 9 bytes, images when stored), and
// the cached embedding of each observation (dim floats).
nlohmann::json StorageOf(const std::string& dir, int embed_dim, bool images) {
  store::LifelongStore st = store::LifelongStore::OpenReadOnly(dir);
  const store::StoreSummary sum = st.Summarize();
  const store::StoreMeta& m = st.meta();
  const double image_bytes = images ? double(m.cameras.size()) * m.image_height * m.image_width * 3 : 0.0;
  const double raw = double(sum.samples) * (8 + 4 + 8 + 8.0 * m.physics_size + 2 * (15 * 4 + 9 + image_bytes)) +
                     double(sum.observations) * 4.0 * embed_dim;
  return {{"samples", sum.samples}, {"observations", sum.observations}, {"bytes", sum.bytes},
          {"bytes_per_step", sum.samples ? double(sum.bytes) / sum.samples : 0.0},
          {"raw_bytes_per_step", sum.samples ? raw / sum.samples : 0.0},
          {"compression", sum.bytes ? raw / double(sum.bytes) : 0.0}};
}

}  // namespace

nlohmann::json RunStoreBench(const StoreBenchConfig& config, const std::function<void(const std::string&)>& progress) {
  if (config.dir.empty()) throw Error("bench store needs a directory for its stores (--dir)");
  AgentConfig agent;
  agent.vlm_dir = config.vlm_dir;
  const std::string vlm_dir = ResolvedVlmDir(agent);
  Bench b{config, progress, std::make_shared<const vlm::Detector>(vlm::Detector::Load(vlm_dir)),
          Sha256File((fs::path(vlm_dir) / "model.safetensors").string())};
  const std::string plain = (fs::path(config.dir) / "no_images").string();
  const std::string with_images = (fs::path(config.dir) / "images").string();
  const std::string small = (fs::path(config.dir) / "render").string();
  b.Fill(plain, config.observations, false);
  b.Fill(with_images, config.image_observations, true);
  b.Fill(small, config.render_observations, false);
  nlohmann::json out;
  progress("scoring the cache");
  out["cache_scoring"] = b.ScoreCache(plain);
  const ExtractionStats cache = b.Extract(plain, b.sha);
  out["extraction_from_cache"] = cache.ToJson();
  progress("re-embedding stored images");
  const std::string other(64, '0');  // weights the caches were not made with
  const ExtractionStats images = b.Extract(with_images, other);
  out["re_embed_from_images"] = {{"observations", images.re_embedded}, {"seconds", images.embed_s},
                                 {"observations_per_s", images.re_embedded / images.embed_s}};
  progress("re-rendering stored states");
  const ExtractionStats rendered = b.Extract(small, other);
  out["re_render_from_states"] = {{"observations", rendered.re_rendered}, {"seconds", rendered.embed_s},
                                  {"observations_per_s", rendered.re_rendered / rendered.embed_s}};
  out["predicate_from_states"] = {{"observations", cache.observations}, {"seconds", cache.predicate_s},
                                  {"observations_per_s", cache.observations / cache.predicate_s}};
  const int dim = b.detector->config().embed_dim;
  out["storage"] = {{"without_images", StorageOf(plain, dim, false)}, {"with_images", StorageOf(with_images, dim, true)}};
  return out;
}

}  // namespace lcagent::agent
